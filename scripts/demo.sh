#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: installs the packages, builds the `avin` tool,
# generates a small dataset, plans one 2D and one SE(2) footprint query on a bundled real map and
# writes PNGs of map and path under out/. Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
JOBS=${JOBS:-$(nproc)}
OUT="$ROOT/out"

"$ROOT/scripts/install-deps.sh"
cmake -S "$ROOT" -B "$ROOT/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$ROOT/build" -j"$JOBS" --target avin
AVIN="$ROOT/build/src/avin"
mkdir -p "$OUT"

echo "== dataset: 2D random obstacles, 32x32, 50/10/10 environments x 7 tasks =="
"$AVIN" generate --kind grid2d --size 32 --train 50 --val 10 --test 10 --seed 1 --out "$OUT/data"
"$AVIN" show "$OUT/data/grid2d_32_train.avds" --index 0 --png "$OUT/dataset_grid2d_32.png"

echo "== 2D query on maps/depot.yaml (0.05 m cells, 8-connected A*) =="
"$AVIN" plan --map "$ROOT/maps/depot.yaml" --mode 2d --start 2,2 --goal 25,12 --png "$OUT/plan_depot_2d.png"

echo "== SE(2) Centauro footprint query on maps/depot.yaml (resampled to 0.2 m, 16 headings) =="
"$AVIN" plan --map "$ROOT/maps/depot.yaml" --mode se2 --start 2,2,0 --goal 25,12,1.5708 \
  --heuristic dijkstra2d_turn --png "$OUT/plan_depot_se2.png"

echo "pictures: $OUT/plan_depot_2d.png $OUT/plan_depot_se2.png $OUT/dataset_grid2d_32.png"
