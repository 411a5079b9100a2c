#!/usr/bin/env bash
# Builds the libFuzzer targets in fuzz/ (Torch-free layers, clang, ASan + UBSan) in build-fuzz/ and
# runs each of them for a while on a copy of its seed corpus (fuzz/corpus/<target>/ is never
# modified). Idempotent: installs clang only when it is missing, reuses build-fuzz/.
#
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET]      (default 600; "scripts/fuzz.sh 10" is a smoke run)
#   FUZZ_TARGETS="fuzz_png fuzz_pgm"  run only these targets (default: all)
#   JOBS=N                            build parallelism (default 1)
#   FUZZ_PARALLEL=N                   targets fuzzed at the same time (default: 2 for runs of at
#                                     most 60 s per target on 2+ cores, else 1)
#
# Crash, timeout and out-of-memory reproducers go to build-fuzz/artifacts/<target>/, each run's
# output to build-fuzz/fuzz-logs/<target>.log. Prints a table target / executions / exec/s /
# result and exits non-zero if any target found anything (or did not build).
# Reproduce a finding:  build-fuzz/fuzz/<target> <reproducer file>
# Minimise it:          build-fuzz/fuzz/<target> -minimize_crash=1 -runs=100000 <reproducer file>
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
SECONDS_PER_TARGET=${1:-600}
JOBS=${JOBS:-1}
BUILD="$ROOT/build-fuzz"

if ! [[ "$SECONDS_PER_TARGET" =~ ^[0-9]+$ ]] || [ "$SECONDS_PER_TARGET" -lt 1 ]; then
  echo "usage: $0 [SECONDS_PER_TARGET]   (a positive integer, default 600)" >&2
  exit 2
fi

ALL_TARGETS=(fuzz_benchmark_config fuzz_map_server fuzz_pgm fuzz_png fuzz_movingai_map fuzz_movingai_scen
             fuzz_footprint fuzz_dataset fuzz_model_archive fuzz_calibration fuzz_model_card)

# Largest input per format: enough for the seeds and a few times more, small enough to stay fast.
max_len() {
  case "$1" in
    fuzz_map_server | fuzz_footprint | fuzz_model_card) echo 4096 ;;
    fuzz_calibration) echo 8192 ;;
    fuzz_benchmark_config | fuzz_movingai_scen) echo 8192 ;;
    fuzz_pgm | fuzz_png | fuzz_movingai_map | fuzz_dataset) echo 16384 ;;
    *) echo 65536 ;;
  esac
}

# --- clang and libFuzzer: the project installer has them (installs only what is missing) ---
"$ROOT/scripts/install-deps.sh"

# --- configure and build ---
if [ -f "$BUILD/CMakeCache.txt" ] && ! grep -q '^CMAKE_CXX_COMPILER:[A-Z]*=.*clang++' "$BUILD/CMakeCache.txt"; then
  echo "fuzz: $BUILD was configured with another compiler; remove it and rerun" >&2
  exit 2
fi
echo "== configure $BUILD =="
CC=clang CXX=clang++ cmake -S "$ROOT" -B "$BUILD" -DAVIN_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null

if [ -n "${FUZZ_TARGETS:-}" ]; then
  read -r -a TARGETS <<<"$FUZZ_TARGETS"
else
  TARGETS=("${ALL_TARGETS[@]}")
fi

echo "== build ${TARGETS[*]} =="
mkdir -p "$BUILD/fuzz-logs"
build_failed=()
for t in "${TARGETS[@]}"; do
  if ! nice cmake --build "$BUILD" -j"$JOBS" --target "$t" >"$BUILD/fuzz-logs/build-$t.log" 2>&1; then
    echo "fuzz: $t did not build (see $BUILD/fuzz-logs/build-$t.log):" >&2
    tail -n 20 "$BUILD/fuzz-logs/build-$t.log" >&2
    build_failed+=("$t")
  fi
done

# --- earlier findings (fuzz/findings/<target>-<name>): each must now run clean ---
regressions=0
for f in "$ROOT"/fuzz/findings/*; do
  [ -f "$f" ] || continue
  t=$(basename "$f"); t=${t%%-*}
  [ -x "$BUILD/fuzz/$t" ] || continue
  if ! timeout 20 "$BUILD/fuzz/$t" -rss_limit_mb=2048 -malloc_limit_mb=128 "$f" >"$BUILD/fuzz-logs/replay.log" 2>&1; then
    echo "fuzz: earlier finding $(basename "$f") reproduces again:" >&2
    tail -n 20 "$BUILD/fuzz-logs/replay.log" >&2
    regressions=$((regressions + 1))
  fi
done
echo "== earlier findings replayed: $regressions regression(s) =="

# --- run ---
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# The targets write each input to a file: keep those on a RAM file system when there is one
# (removed at the end, also what a crashed target left behind).
FUZZ_TMP=$(mktemp -d /dev/shm/avin-fuzz-run.XXXXXX 2>/dev/null || mktemp -d)
trap 'rm -rf "$FUZZ_TMP"' EXIT
export TMPDIR="$FUZZ_TMP"
mkdir -p "$BUILD/fuzz-work"

# run_target <target>: fuzzes it, writes "target|executions|exec/s|result" to fuzz-logs/<target>.result.
run_target() {
  local t=$1
  local exe="$BUILD/fuzz/$t" work="$BUILD/fuzz-work/$t" art="$BUILD/artifacts/$t"
  local log="$BUILD/fuzz-logs/$t.log" res="$BUILD/fuzz-logs/$t.result"
  rm -rf "$work"
  mkdir -p "$work/corpus" "$art"
  if [ -d "$ROOT/fuzz/corpus/$t" ]; then
    cp -r "$ROOT/fuzz/corpus/$t/." "$work/corpus/"
  fi
  local args=(-max_total_time="$SECONDS_PER_TARGET" -max_len="$(max_len "$t")" -timeout=10 -rss_limit_mb=2048
              -artifact_prefix="$art/" -print_final_stats=1)
  if [ -f "$ROOT/fuzz/$t.dict" ]; then
    args+=(-dict="$ROOT/fuzz/$t.dict")
  fi
  local rc=0
  (cd "$work" && nice "$exe" "${args[@]}" "$work/corpus") >"$log" 2>&1 || rc=$?

  local execs rate result what unit
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  if [ -z "$execs" ]; then  # no final stats after a crash: the last status line
    execs=$(grep -oE '^#[0-9]+' "$log" | tail -n 1 | tr -d '#' || true)
  fi
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  if [ -z "$rate" ]; then
    rate=$(grep -oE 'exec/s: [0-9]+' "$log" | tail -n 1 | sed 's/exec\/s: //' || true)
  fi
  if [ "$rc" -eq 0 ]; then
    result="ok"
  else
    what=$(grep -m1 -oE "terminate called after throwing an instance of '[^']*'|SUMMARY: [A-Za-z]+Sanitizer: .*|runtime error: .*|ERROR: libFuzzer: [a-z-]+|==[0-9]+== ERROR: [A-Za-z]+: [^ ]+" "$log" || true)
    unit=$(grep -oE "Test unit written to [^ ]+" "$log" | tail -n 1 | sed 's/Test unit written to //' || true)
    result="FOUND (rc $rc): ${what:-see $log}${unit:+; $unit}"
  fi
  echo "$t|${execs:--}|${rate:--}|$result" >"$res"
}

# Short (smoke) runs fuzz two targets at a time where there are two cores, long runs one.
if [ -z "${FUZZ_PARALLEL:-}" ]; then
  FUZZ_PARALLEL=1
  if [ "$SECONDS_PER_TARGET" -le 60 ] && [ "$(nproc)" -ge 2 ]; then FUZZ_PARALLEL=2; fi
fi
PARALLEL=$FUZZ_PARALLEL
echo "== fuzzing ${#TARGETS[@]} target(s), ${SECONDS_PER_TARGET}s each, $PARALLEL at a time =="
for t in "${TARGETS[@]}"; do
  rm -f "$BUILD/fuzz-logs/$t.result"
  if [ ${#build_failed[@]} -gt 0 ] && printf '%s\n' "${build_failed[@]}" | grep -x "$t" >/dev/null; then
    echo "$t|-|-|BUILD FAILED" >"$BUILD/fuzz-logs/$t.result"
    continue
  fi
  while [ "$(jobs -rp | wc -l)" -ge "$PARALLEL" ]; do
    wait -n || true
  done
  echo "   $t"
  run_target "$t" &
done
wait

found=0
rows=()
for t in "${TARGETS[@]}"; do
  r=$(cat "$BUILD/fuzz-logs/$t.result" 2>/dev/null || echo "$t|-|-|no result (see $BUILD/fuzz-logs/$t.log)")
  case "$r" in *"|ok") ;; *) found=1 ;; esac
  rows+=("$r")
done

echo
printf '%-24s %12s %8s  %s\n' target executions exec/s result
for r in "${rows[@]}"; do
  IFS='|' read -r t e s res <<<"$r"
  printf '%-24s %12s %8s  %s\n' "$t" "$e" "$s" "$res"
done
echo "logs: $BUILD/fuzz-logs/   artifacts: $BUILD/artifacts/"
[ "$regressions" -eq 0 ] || found=1
exit "$found"
