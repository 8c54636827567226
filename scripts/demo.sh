#!/usr/bin/env bash
# The main job end to end: installs what is missing, builds rovar (Release), validates the
# embedded sample recording (a simulated unseen home, practical conditions), runs every
# registered tracker on it and prints the ATE table, then runs the quick paper suite
# (rovar experiment --quick: eight short simulated recordings, every tracker, report.md
# and report.html with the error CDFs). Outputs go to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${JOBS:-$(nproc)}
SAMPLE=data/sample/home-practical-walk

scripts/bootstrap.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DROVAR_WITH_TORCH=ON >/dev/null
cmake --build build -j"$JOBS" --target rovar

echo "== rovar inspect $SAMPLE =="
build/src/apps/rovar inspect "$SAMPLE"
echo
echo "== rovar compare --data $SAMPLE --out out/demo --force =="
build/src/apps/rovar compare --data "$SAMPLE" --out out/demo --force
echo
echo "== rovar experiment --suite paper --quick --out out/demo/experiment =="
build/src/apps/rovar experiment --suite paper --quick --out out/demo/experiment
sed -n '/^| condition/,/^$/p' out/demo/experiment/report.md
