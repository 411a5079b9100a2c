#!/usr/bin/env bash
# Trains the shipped AVIN-SE2 model (resumable: rerun the same command to continue from the checkpoint).
# Usage: scripts/train-se2.sh [CPU_BUDGET_MIN]     e.g. scripts/train-se2.sh 600
# The SE(2) datasets (Centauro, 0.2 m cells, 16 headings) are regenerated deterministically (seed 1)
# when missing. Schedule: the paper's cyclic learning rate (cosine, warm restarts, each cycle 1.5x
# longer, its initial lr x0.95), with each stage's first cycle below.
#
# Stages, each resumable (RUN selects one; rerun the same command to continue it):
#   RUN=nocontext  the first run: from scratch, without footprint context (models/avinse2_se2_32_nocontext.pt)
#   RUN=context    from its best epoch (75), with footprint context (the reward module sees the
#                  footprint's reach around each level's block) and an exponential moving average of
#                  the weights (decay 0.999 per step, ~3.7 epochs) for validation and the model file;
#                  first cycle 44 epochs from lr 0.00069, where the first run stood in its second cycle
#                  (models/avinse2_se2_32_context.pt)
#   RUN=invalid    from the context run's best epoch (35), adding the
#                  invalid-action loss (--invalid-action-loss 1: -log P(valid actions) at every
#                  sample's pose, beyond the paper), averaging as before, a 24-epoch cosine from lr
#                  0.0003 (models/avinse2_se2_32_invalid.pt; the shipped model of 2026-12-14 04:00)
#   RUN=control    the same as RUN=invalid without the invalid-action loss: its matched control
#                  (models/avinse2_se2_32_control.pt)
#   RUN=dagger     dataset aggregation (beyond the paper): the invalid-action model (epoch 20) is rolled
#                  out on the training set and the expert relabels up to two poses of each failed or
#                  suboptimal rollout (avin dagger; $DATA/se2_32_train_dagger1.avds, the training set
#                  plus the new tasks); fine-tuned from that model on the aggregate, invalid-action loss
#                  and averaging as before, a 24-epoch cosine from lr 0.0003 (models/avinse2_se2_32_dagger.pt)
#   RUN=dagger2    the second aggregation: that model's best epoch rolled out on the training set (the
#                  first 5000 environments of the first aggregate), up to two relabelled poses per failed
#                  or suboptimal rollout added to the first aggregate ($DATA/se2_32_train_dagger2.avds);
#                  fine-tuned from it, a 12-epoch cosine from lr 0.0003: the shipped model (default;
#                  models/avinse2_se2_32.pt)
# Budgets: CPU_BUDGET_MIN counts the stage's own CPU only; the earlier stages' are in their cards.
set -euo pipefail
cd "$(dirname "$0")/.."
BUDGET=${1:-600}
SIZE=${SIZE:-32}
AVIN=${AVIN:-build/src/avin}
DATA=${DATA:-data}
THREADS=${THREADS:-2}
RUN=${RUN:-dagger2}
[ -f "$DATA/se2_${SIZE}_train.avds" ] || "$AVIN" generate --kind se2 --size "$SIZE" --seed 1 --out "$DATA"
export OMP_WAIT_POLICY=PASSIVE
# LibTorch's BLAS (OpenBLAS) would start its own spinning thread beside the intra-op threads (CPU
# time that counts against the budget without training anything).
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
DATA_NOTE="data: avin generate --kind se2 --size $SIZE --seed 1 (5000/715/715 environments x 7 tasks, Centauro, \
0.2 m cells, 16 headings). Budget: $BUDGET CPU-minutes on the 2-core reference platform; the paper trained ~1500 \
epochs on a GPU, so the cut is in epochs (see epochs_done); validation on 100 of the 715 validation environments."
TRAIN="$DATA/se2_${SIZE}_train.avds"
VALIDATE_EVERY=5
if [ "$RUN" = dagger ]; then
  TRAIN="$DATA/se2_${SIZE}_train_dagger1.avds"
  VALIDATE_EVERY=4
  [ -f "$TRAIN" ] || "$AVIN" dagger --model "models/avinse2_se2_${SIZE}_invalid.pt" --data "$DATA/se2_${SIZE}_train.avds" \
    --out "$TRAIN" --states-per-task 2 --seed 1 --threads "$THREADS"
fi
if [ "$RUN" = dagger2 ]; then
  TRAIN="$DATA/se2_${SIZE}_train_dagger2.avds"
  VALIDATE_EVERY=3
  [ -f "$TRAIN" ] || "$AVIN" dagger --model "models/avinse2_se2_${SIZE}_dagger.pt" \
    --data "$DATA/se2_${SIZE}_train_dagger1.avds" --max-envs 5000 --out "$TRAIN" --states-per-task 2 --seed 2 \
    --threads "$THREADS"
fi
common=(--arch AVINSE2 --size "$SIZE" --train "$TRAIN" --val "$DATA/se2_${SIZE}_val.avds"
        --schedule cyclic --epochs 1500 --cpu-budget-min "$BUDGET" --validate-every "$VALIDATE_EVERY" --val-envs 100
        --checkpoint-min 5 --threads "$THREADS")
if [ "$RUN" = nocontext ]; then
  exec "$AVIN" train "${common[@]}" --out "models/avinse2_se2_${SIZE}_nocontext.pt" --footprint-context false \
    --seed 1 --card-note "$DATA_NOTE"
fi
if [ "$RUN" = context ]; then
  exec "$AVIN" train "${common[@]}" --out "models/avinse2_se2_${SIZE}_context.pt" --footprint-context true \
    --init-weights "models/avinse2_se2_${SIZE}_nocontext.pt" --lr 0.00069 --cycle-epochs 44 --weight-average 0.999 \
    --seed 2 --card-note "$DATA_NOTE Fine-tuned from models/avinse2_se2_${SIZE}_nocontext.pt (epoch 75 of a run \
without footprint context, 13,840 CPU-s; see its card) with footprint context and weight averaging."
fi
if [ "$RUN" = dagger ]; then
  exec "$AVIN" train "${common[@]}" --out "models/avinse2_se2_${SIZE}_dagger.pt" --footprint-context true \
    --init-weights "models/avinse2_se2_${SIZE}_invalid.pt" --lr 0.0003 --cycle-epochs 24 --weight-average 0.999 \
    --invalid-action-loss 1 --seed 4 --card-note "$DATA_NOTE Fine-tuned from \
models/avinse2_se2_${SIZE}_invalid.pt (epoch 20 of the invalid-action run; see its card) on $TRAIN: the training set \
plus up to 2 expert-relabelled poses of each failed or suboptimal rollout of that model (avin dagger --states-per-task 2 \
--seed 1), invalid-action loss weight 1 (RUN=dagger)."
fi
if [ "$RUN" = dagger2 ]; then
  exec "$AVIN" train "${common[@]}" --out "models/avinse2_se2_${SIZE}.pt" --footprint-context true \
    --init-weights "models/avinse2_se2_${SIZE}_dagger.pt" --lr 0.0003 --cycle-epochs 12 --weight-average 0.999 \
    --invalid-action-loss 1 --seed 5 --card-note "$DATA_NOTE Fine-tuned from \
models/avinse2_se2_${SIZE}_dagger.pt (the first aggregation's run; see its card) on $TRAIN: the first aggregate plus up \
to 2 expert-relabelled poses of each failed or suboptimal rollout of that model on the training set (avin dagger \
--max-envs 5000 --states-per-task 2 --seed 2), invalid-action loss weight 1 (RUN=dagger2)."
fi
case "$RUN" in
  invalid) OUT="models/avinse2_se2_${SIZE}_invalid.pt"; LAMBDA=1 ;;
  control) OUT="models/avinse2_se2_${SIZE}_control.pt"; LAMBDA=0 ;;
  *) echo "train-se2.sh: RUN must be nocontext, context, invalid, control, dagger or dagger2, got '$RUN'" >&2; exit 2 ;;
esac
exec "$AVIN" train "${common[@]}" --out "$OUT" --footprint-context true \
  --init-weights "models/avinse2_se2_${SIZE}_context.pt" --lr 0.0003 --cycle-epochs 24 --weight-average 0.999 \
  --invalid-action-loss "$LAMBDA" --seed 3 --card-note "$DATA_NOTE Fine-tuned from \
models/avinse2_se2_${SIZE}_context.pt (epoch 35 of the context run, itself fine-tuned from the first run's epoch 75; \
see their cards), invalid-action loss weight $LAMBDA (RUN=$RUN)."
