#!/usr/bin/env bash
# Trains the shipped AVIN-SE2 model (resumable: rerun the same command to continue from the checkpoint).
# Usage: scripts/train-se2.sh [CPU_BUDGET_MIN]     e.g. scripts/train-se2.sh 600
# The SE(2) datasets (Centauro, 0.2 m cells, 16 headings) are regenerated deterministically (seed 1)
# when missing. Schedule: the paper's cyclic learning rate (first cycle 48 epochs, x1.5, lr x0.95).
# The shipped run began before AVIN-SE2 had footprint context (NetworkConfig::footprintContext), so it
# resumes without it.
set -euo pipefail
cd "$(dirname "$0")/.."
BUDGET=${1:-600}
SIZE=${SIZE:-32}
AVIN=${AVIN:-build/src/avin}
DATA=${DATA:-data}
THREADS=${THREADS:-2}
[ -f "$DATA/se2_${SIZE}_train.avds" ] || "$AVIN" generate --kind se2 --size "$SIZE" --seed 1 --out "$DATA"
export OMP_WAIT_POLICY=PASSIVE
# LibTorch's BLAS (OpenBLAS) would start its own spinning thread beside the intra-op threads (CPU
# time that counts against the budget without training anything).
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
exec "$AVIN" train --arch AVINSE2 --size "$SIZE" --train "$DATA/se2_${SIZE}_train.avds" \
  --val "$DATA/se2_${SIZE}_val.avds" --out "models/avinse2_se2_${SIZE}.pt" --schedule cyclic --epochs 1500 \
  --footprint-context false --cpu-budget-min "$BUDGET" --validate-every 5 --val-envs 100 --checkpoint-min 5 --threads "$THREADS" --seed 1 \
  --card-note "data: avin generate --kind se2 --size $SIZE --seed 1 (5000/715/715 environments x 7 tasks, Centauro, \
0.2 m cells, 16 headings). Budget: $BUDGET CPU-minutes on the 2-core reference platform; the paper trained ~1500 \
epochs on a GPU, so the cut is in epochs (see epochs_done); validation on 100 of the 715 validation environments."
