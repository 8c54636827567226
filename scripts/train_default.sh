#!/usr/bin/env bash
# Reproduces the learned-fusion models the demo and `rovar track --method rovar|rovar-net|bb`
# use by default: data/models/fusion_net.pt (FusionNet, through the shipped anchor
# selector) and data/models/bb_net.pt (BlackBoxNet, the paper's black box, every anchor).
# Training data: simulated in the TRAINED environments only (office-1, office-2; the
# unseen ones stay unseen): 6 rounds of every path x {favorable, practical} x {walk, run},
# seeds from 1, split 70 / 10 / 20 by recording. Deterministic (fixed seeds, one thread).
# About 3 minutes (FusionNet) and 7 minutes (BlackBoxNet) on the 2-core machine.
set -euo pipefail
cd "$(dirname "$0")/.."
ROVAR=${ROVAR:-build/src/apps/rovar}
"$ROVAR" train --model rovar --rounds 6 --seed 1 --out data/models/fusion_net.pt
"$ROVAR" train --model bb --rounds 6 --seed 1 --out data/models/bb_net.pt
