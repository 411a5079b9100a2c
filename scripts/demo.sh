#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: installs the packages, builds, and runs the default
# OMPL benchmark comparison (benchmarks/configs/default.cfg: this library's lattice A*, AVIN-guided
# search and AVIN rollout against RRTConnect and BIT* on SE(2) footprint problems), printing the
# summary table; then plans one 2D and one SE(2) query with the `avin` tool. Outputs under out/.
# Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
JOBS=${JOBS:-$(nproc)}
OUT="$ROOT/out"

"$ROOT/scripts/install-deps.sh"
cmake -S "$ROOT" -B "$ROOT/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$ROOT/build" -j"$JOBS" --target avin avin_benchmark
mkdir -p "$OUT"

echo "== OMPL benchmark: benchmarks/configs/default.cfg (about 2-3 minutes) =="
"$ROOT/build/avin_benchmark" "$ROOT/benchmarks/configs/default.cfg"

echo "== hard SE(2) problems: benchmarks/configs/hard.cfg (30 queries where lattice A* expands >= 100,000 states; about 2 minutes) =="
"$ROOT/build/avin_benchmark" "$ROOT/benchmarks/configs/hard.cfg"
python3 "$ROOT/scripts/compare_to_baseline.py" --baseline LatticeAStar_footprint2d_turn "$OUT/benchmarks/hard.db"

AVIN="$ROOT/build/src/avin"
echo "== dataset: 2D random obstacles, 32x32, 50/10/10 environments x 7 tasks =="
"$AVIN" generate --kind grid2d --size 32 --train 50 --val 10 --test 10 --seed 1 --out "$OUT/data" --force  # rerun: same files
"$AVIN" show "$OUT/data/grid2d_32_train.avds" --index 0 --png "$OUT/dataset_grid2d_32.png"
echo "== one 2D and one SE(2) (Centauro footprint) query on maps/depot.yaml =="
"$AVIN" plan --map "$ROOT/maps/depot.yaml" --mode 2d --start 2,2 --goal 25,12 --png "$OUT/plan_depot_2d.png"
"$AVIN" plan --map "$ROOT/maps/depot.yaml" --mode se2 --start 2,2,0 --goal 25,12,1.5708 \
  --heuristic dijkstra2d_turn --png "$OUT/plan_depot_se2.png"

echo "benchmark logs, databases and plots: $OUT/benchmarks/ (default*.log, default.db, default_*.png; hard*)"
echo "pictures: $OUT/plan_depot_2d.png $OUT/plan_depot_se2.png $OUT/dataset_grid2d_32.png"
