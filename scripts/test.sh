#!/usr/bin/env bash
# The test suite, from a fresh Debian 12 machine: installs the packages, builds, runs ctest, runs the
# Torch-free tests under ASan+UBSan, a short libFuzzer smoke run of every parser (scripts/fuzz.sh),
# and checks that a downstream project can find_package(avin_ompl).
# Idempotent; reuses build directories when they exist.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
JOBS=${JOBS:-$(nproc)}

"$ROOT/scripts/install-deps.sh"

echo "== build (Release) =="
cmake -S "$ROOT" -B "$ROOT/build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$ROOT/build/install" >/dev/null
cmake --build "$ROOT/build" -j"$JOBS"

echo "== ctest =="
(cd "$ROOT/build" && ctest --output-on-failure -j"$JOBS")

echo "== Torch-free layers under AddressSanitizer + UndefinedBehaviorSanitizer =="
cmake -S "$ROOT" -B "$ROOT/build-asan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAVIN_SANITIZE=ON >/dev/null
cmake --build "$ROOT/build-asan" -j"$JOBS" --target avin_core_tests
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 "$ROOT/build-asan/tests/avin_core_tests" --gtest_brief=1

echo "== libFuzzer targets: earlier findings replayed, 10 s per parser =="
JOBS="$JOBS" "$ROOT/scripts/fuzz.sh" 10

echo "== installed package + downstream find_package(avin_ompl) =="
rm -rf "$ROOT/build/install"
cmake --install "$ROOT/build" >/dev/null
cmake -S "$ROOT/tests/downstream" -B "$ROOT/build/downstream" -DCMAKE_PREFIX_PATH="$ROOT/build/install" \
  -DAVIN_MODELS_DIR="$ROOT/models" >/dev/null
cmake --build "$ROOT/build/downstream" -j"$JOBS"
"$ROOT/build/downstream/downstream"
"$ROOT/build/downstream/downstream_ompl"

echo "== all tests passed =="
