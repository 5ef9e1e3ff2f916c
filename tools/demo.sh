#!/usr/bin/env bash
# Installs what dvs needs, builds it, and stabilizes the bundled real sample with the bundled
# weights; prints where the output went.
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/install-deps.sh
build_dir=${DVS_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDVS_BUILD_TESTS=OFF \
  -DDVS_BUILD_BENCH=OFF
cmake --build "$build_dir" -j "$(nproc)"

mkdir -p out
# The bundled real sample (tests/data/phone-sample/README.md) with the bundled weights (weights/);
# the sensor log beside the video (sample.sensors.csv) is found automatically.
"$build_dir/tools/dvs_run" tests/data/phone-sample/sample.mp4 -o out/sample_stabilized.mp4 -y \
  --path-csv out/sample_path.csv --plot out/sample_path.png --side-by-side out/sample_side_by_side.mp4
echo "demo: stabilized video written to $(pwd)/out/sample_stabilized.mp4"
echo "demo: camera path $(pwd)/out/sample_path.csv, plot $(pwd)/out/sample_path.png," \
  "side by side $(pwd)/out/sample_side_by_side.mp4"
