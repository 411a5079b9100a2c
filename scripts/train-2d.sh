#!/usr/bin/env bash
# Trains the shipped 2D models (resumable: rerun the same command to continue from the checkpoint).
# Usage: scripts/train-2d.sh ARCH KIND [CPU_BUDGET_MIN]   e.g. scripts/train-2d.sh AVIN2D grid2d 120
# Environment: THREADS (intra-op threads, 2), FEATURES (hidden reward features, 150 = the paper; other
# widths write models/<arch>_<kind>_<size>_f<FEATURES>.pt), AVIN (the avin binary), DATA (dataset folder),
# SIZE (32), OPENBLAS_NUM_THREADS (1), CORNER_CUTTING (1 = the authors' world: diagonal moves may pass between
# two blocked cells; datasets in <DATA>_cc, model models/<arch>_<kind>_<size>[_f<N>]_cc.pt).
# The datasets are regenerated deterministically (seed 1) when missing.
set -euo pipefail
cd "$(dirname "$0")/.."
ARCH=${1:?arch: VIN | HVIN | AVIN2D}
KIND=${2:?kind: grid2d | maze2d}
BUDGET=${3:-120}
SIZE=${SIZE:-32}
AVIN=${AVIN:-build/src/avin}
DATA=${DATA:-data}
THREADS=${THREADS:-2}
FEATURES=${FEATURES:-150}   # hidden reward features (the paper: 150); other widths get their own model name
CORNER_CUTTING=${CORNER_CUTTING:-0}
generateFlags=""
world=""
if [ "$CORNER_CUTTING" = 1 ]; then
  DATA=${DATA}_cc
  generateFlags="--corner-cutting"
  world=" --corner-cutting (diagonal moves may pass between two blocked cells, as in the authors' expert)"
fi
[ -f "$DATA/${KIND}_${SIZE}_train.avds" ] || "$AVIN" generate --kind "$KIND" --size "$SIZE" --seed 1 $generateFlags --out "$DATA"
name=$(echo "$ARCH" | tr 'A-Z' 'a-z')_${KIND}_${SIZE}
cut="the cut is in epochs (see epochs_done)"
if [ "$FEATURES" != 150 ]; then
  name=${name}_f${FEATURES}
  cut="the cut is in epochs (see epochs_done) and in the hidden reward features ($FEATURES instead of 150, so that more epochs fit the budget)"
fi
[ "$CORNER_CUTTING" = 1 ] && name=${name}_cc
# OpenMP threads spin while waiting; on a shared 2-core machine passive waiting keeps training stable.
export OMP_WAIT_POLICY=PASSIVE
# LibTorch's BLAS (OpenBLAS) would start its own spinning thread beside the intra-op threads; its CPU time
# would count against the budget without training anything.
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
exec "$AVIN" train --arch "$ARCH" --size "$SIZE" --train "$DATA/${KIND}_${SIZE}_train.avds" \
  --val "$DATA/${KIND}_${SIZE}_val.avds" --out "models/${name}.pt" --schedule cyclic --epochs 1500 \
  --cpu-budget-min "$BUDGET" --validate-every 5 --val-envs 200 --checkpoint-min 5 --threads "$THREADS" --features "$FEATURES" --seed 1 \
  --card-note "data: avin generate --kind $KIND --size $SIZE --seed 1$world (5000/715/715 environments x 7 tasks). \
Budget: $BUDGET CPU-minutes on 2 CPU cores (the same for VIN, HVIN and AVIN); the paper trained ~1500 epochs \
on a GPU, so $cut; validation on 200 of the 715 validation environments."

