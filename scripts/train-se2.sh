#!/usr/bin/env bash
# Trains the shipped AVIN-SE2 model (resumable: rerun the same command to continue from the checkpoint).
# Usage: scripts/train-se2.sh [CPU_BUDGET_MIN]     e.g. scripts/train-se2.sh 600
# The SE(2) datasets (Centauro, 0.2 m cells, 16 headings) are regenerated deterministically (seed 1)
# when missing. Schedule: the paper's cyclic learning rate (cosine, warm restarts, each cycle 1.5x
# longer, its initial lr x0.95), here with a first cycle of 44 epochs from lr 0.00069.
#
# The run starts from models/avinse2_se2_32_nocontext.pt: the best validated epoch (75) of the first
# run (78 epochs from scratch without footprint context, 13,840 CPU-s; RUN=nocontext resumes it),
# where that run stood in its second cycle (lr 0.00069, 44 epochs to the cycle's end). This run adds
# footprint context (the reward module sees the footprint's reach around each level's block) and
# an exponential moving average of the weights (decay 0.999 per step, ~3.7 epochs) for validation
# and the model file. Budgets: CPU_BUDGET_MIN counts this run's CPU only; the first run's is in
# its card.
set -euo pipefail
cd "$(dirname "$0")/.."
BUDGET=${1:-600}
SIZE=${SIZE:-32}
AVIN=${AVIN:-build/src/avin}
DATA=${DATA:-data}
THREADS=${THREADS:-2}
RUN=${RUN:-context}
[ -f "$DATA/se2_${SIZE}_train.avds" ] || "$AVIN" generate --kind se2 --size "$SIZE" --seed 1 --out "$DATA"
export OMP_WAIT_POLICY=PASSIVE
# LibTorch's BLAS (OpenBLAS) would start its own spinning thread beside the intra-op threads (CPU
# time that counts against the budget without training anything).
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
DATA_NOTE="data: avin generate --kind se2 --size $SIZE --seed 1 (5000/715/715 environments x 7 tasks, Centauro, \
0.2 m cells, 16 headings). Budget: $BUDGET CPU-minutes on the 2-core reference platform; the paper trained ~1500 \
epochs on a GPU, so the cut is in epochs (see epochs_done); validation on 100 of the 715 validation environments."
common=(--arch AVINSE2 --size "$SIZE" --train "$DATA/se2_${SIZE}_train.avds" --val "$DATA/se2_${SIZE}_val.avds"
        --schedule cyclic --epochs 1500 --cpu-budget-min "$BUDGET" --validate-every 5 --val-envs 100
        --checkpoint-min 5 --threads "$THREADS")
if [ "$RUN" = nocontext ]; then
  exec "$AVIN" train "${common[@]}" --out "models/avinse2_se2_${SIZE}_nocontext.pt" --footprint-context false \
    --seed 1 --card-note "$DATA_NOTE"
fi
exec "$AVIN" train "${common[@]}" --out "models/avinse2_se2_${SIZE}.pt" --footprint-context true \
  --init-weights "models/avinse2_se2_${SIZE}_nocontext.pt" --lr 0.00069 --cycle-epochs 44 --weight-average 0.999 \
  --seed 2 --card-note "$DATA_NOTE Fine-tuned from models/avinse2_se2_${SIZE}_nocontext.pt (epoch 75 of a run \
without footprint context, 13,840 CPU-s; see its card) with footprint context and weight averaging."
