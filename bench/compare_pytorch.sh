#!/usr/bin/env bash
# Side-by-side with PyTorch 1.13 (Debian python3-torch, /usr/bin/python3, 1 thread): the same
# layers and whole step, the same weights (exported from our weight file), an agreement check,
# and a table of medians from one run. PyTorch is only used here, never by the build or tests.
#   bench/compare_pytorch.sh [build-dir]     (a Release build with bench_engine_layers; default build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
bin=$build/bench/engine/bench_engine_layers
[ -x "$bin" ] || { echo "compare_pytorch: $bin not built (cmake --build $build --target bench_engine_layers)" >&2; exit 1; }
/usr/bin/python3 -c 'import torch' 2>/dev/null || { echo "compare_pytorch: /usr/bin/python3 has no torch (apt-get install python3-torch)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$bin" --export="$work"
"$bin" --peak_seconds=3 --benchmark_repetitions=5 --benchmark_display_aggregates_only=true \
  --benchmark_min_time=0.3 --benchmark_out="$work/ours.json" --benchmark_out_format=json \
  --benchmark_filter='^(encoder|head|backward|step/|fma_peak)' \
  | grep -E 'FMA peak|median' || true
OMP_NUM_THREADS=1 /usr/bin/python3 bench/pytorch/compare.py "$work"
