#!/usr/bin/env bash
# Reproduces data/models/anchor_selector.yml, the anchor selector that
# `rovar track --method rf --selector data/models/anchor_selector.yml` uses:
# simulated recordings of the TRAINED environments only (office-1, office-2),
# favorable and practical, walking and running, 2 agents; a logistic-regression chain
# (fast at run time: ~1 us per epoch) on range + power + the context of a preliminary fix
# (no map: `rovar rf-report` measures that the ray-cast wall counts do not help).
# Deterministic: fixed seeds.
set -euo pipefail
cd "$(dirname "$0")/.."
ROVAR=${ROVAR:-build/src/apps/rovar}
OUT=${OUT:-out/train_selector}
mkdir -p "$OUT"
dirs=()
for env in office-1 office-2; do
  for conditions in favorable practical; do
    for motion in walk run; do
      dir="$OUT/$env-$conditions-$motion"
      "$ROVAR" simulate --env "config/environments/$env.yaml" --conditions "$conditions" \
        --motion "$motion" --agents 2 --laps 2 --seed 11 --out "$dir" --force >/dev/null
      dirs+=("$dir")
    done
  done
done
"$ROVAR" train-selector --data "${dirs[@]}" --model logreg --k 3 --seed 42 \
  --out data/models/anchor_selector.yml
