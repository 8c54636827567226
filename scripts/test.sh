#!/usr/bin/env bash
# Installs what is missing, checks the formatting, builds rovar (Release, with libtorch)
# and runs the tests;
# then builds the core again under AddressSanitizer + UndefinedBehaviorSanitizer
# (without libtorch) and runs the tests there too. Exits non-zero on any failure.
#
#   scripts/test.sh            both passes
#   ROVAR_SKIP_SANITIZERS=1 scripts/test.sh   the Release pass only
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${JOBS:-$(nproc)}

scripts/bootstrap.sh
scripts/check_format.sh

start=$(date +%s)
echo "== build (Release) =="
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DROVAR_WITH_TORCH=ON >/dev/null
cmake --build build -j"$JOBS"
echo "== test (Release) =="
ctest --test-dir build --output-on-failure -j"$JOBS"
echo "== Release pass: $(( $(date +%s) - start )) s =="

if [ "${ROVAR_SKIP_SANITIZERS:-0}" != "1" ]; then
  start=$(date +%s)
  echo "== build (ASan+UBSan, no torch) =="
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DROVAR_WITH_TORCH=OFF \
        -DROVAR_SANITIZE=ON -DROVAR_BUILD_BENCH=OFF >/dev/null
  cmake --build build-asan -j"$JOBS"
  echo "== test (ASan+UBSan) =="
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j"$JOBS"
  echo "== sanitizer pass: $(( $(date +%s) - start )) s =="
fi
echo "== all tests passed =="
