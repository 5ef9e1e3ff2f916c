#!/usr/bin/env bash
# Installs what the suite needs, configures and builds dvs in build/, runs every test with ctest.
# Environment: DVS_BUILD_DIR (default build), DVS_WERROR (ON in CI), DVS_JOBS (default nproc).
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/install-deps.sh --test
build_dir=${DVS_BUILD_DIR:-build}
jobs=${DVS_JOBS:-$(nproc)}
# Tests and benchmarks are named explicitly: tools/demo.sh configures the same folder without them,
# and a cached OFF would otherwise leave ctest with nothing to run.
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDVS_WERROR="${DVS_WERROR:-OFF}" \
  -DDVS_BUILD_TESTS=ON -DDVS_BUILD_BENCH=ON
cmake --build "$build_dir" -j "$jobs"
ctest --test-dir "$build_dir" -j "$jobs" --output-on-failure --no-tests=error
