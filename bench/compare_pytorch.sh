#!/usr/bin/env bash
# Side-by-side with PyTorch 1.13 (Debian python3-torch, /usr/bin/python3, 1 thread): the same
# layers and whole step, the same weights (exported from our weight file), an agreement check,
# and a table of medians from one run. PyTorch is only used here, never by the build or tests.
#   bench/compare_pytorch.sh [build-dir]     (a Release build with bench_engine_layers; default build)
#
# What PyTorch runs, so that the two sides are comparable (compare.py prints it and the per-op
# framework kernels from the profiler):
# - 1 thread on both sides (torch.set_num_threads(1), OMP/OpenBLAS/MKL at 1).
# - Memory kept between calls, as our tape's arena is: glibc's malloc is told not to mmap large
#   blocks and not to trim the heap. Without it every b16 activation (66 MB for the first conv)
#   is a fresh mmap whose pages fault in on first touch; on this machine that costs ~3 ms per MB
#   (torch.empty(16,8,270,480).fill_(1) 189 ms with, 2 ms without), so PyTorch's own b16 step
#   measured page faults (fwd+bwd 2.4 s against 0.28 s with the heap kept).
# - An optimized BLAS: PyTorch's linear, LSTM and non-oneDNN convs call libblas.so.3, which on
#   Debian is the Netlib reference BLAS unless OpenBLAS is installed (libopenblas0-pthread). The
#   script points the loader at OpenBLAS where it finds it (DVS_TORCH_BLAS_DIR overrides) and
#   says which BLAS ran; a run on the reference BLAS is marked as such.
# - Denormals are not flushed on either side (our engine sets no FTZ/DAZ and is built without
#   -ffast-math; PyTorch's default is set_flush_denormal(False)).
# - oneDNN (torch.backends.mkldnn) as PyTorch chooses: disabling it makes PyTorch ~3x slower.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
bin=$build/bench/engine/bench_engine_layers
[ -x "$bin" ] || { echo "compare_pytorch: $bin not built (cmake --build $build --target bench_engine_layers)" >&2; exit 1; }
/usr/bin/python3 -c 'import torch' 2>/dev/null || { echo "compare_pytorch: /usr/bin/python3 has no torch (apt-get install python3-torch)" >&2; exit 1; }
blas_dir=${DVS_TORCH_BLAS_DIR:-}
if [ -z "$blas_dir" ]; then
  for d in /usr/lib/x86_64-linux-gnu/openblas-pthread /usr/lib/aarch64-linux-gnu/openblas-pthread; do
    if [ -e "$d/libblas.so.3" ]; then blas_dir=$d; break; fi
  done
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$bin" --export="$work"
"$bin" --peak_seconds=3 --benchmark_repetitions=5 --benchmark_display_aggregates_only=true \
  --benchmark_min_time=0.3 --benchmark_out="$work/ours.json" --benchmark_out_format=json \
  --benchmark_filter='^(encoder|head|backward|step/|fma_peak)' \
  | grep -E 'FMA peak|median' || true
OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 \
  MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=1000000000000 \
  LD_LIBRARY_PATH=${blas_dir}${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH} \
  /usr/bin/python3 bench/pytorch/compare.py "$work" "$bin"
