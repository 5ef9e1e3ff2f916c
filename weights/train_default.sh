#!/usr/bin/env bash
# Regenerates the training data of weights/dvs_default.dvsw and trains it from scratch with the
# exact command recorded in weights/README.md. Deterministic from the seeds (the data) and
# --seed (the training); about 14 minutes. It trains on one thread because a different
# --threads splits each batch differently and so rounds differently; on one thread a rerun on
# the same build and instruction set gives the same bits. (The SIMD kernels are picked at run
# time, so another CPU may round differently.) This small model was not faster on two threads
# here: 0.114 s against 0.093 s per stage-1 update.
#
# usage: weights/train_default.sh [BUILD_DIR] [WORK_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$here/build}" && pwd)  # absolute: the script changes directory
work=${2:-/tmp/dvs-train-default}
synth=$build/tools/dvs_synth
train=$build/tools/dvs_train
for t in "$synth" "$train"; do
  [[ -x $t ]] || { echo "train_default.sh: $t not built (cmake --build $build)" >&2; exit 2; }
done
mkdir -p "$work"
cd "$work"

# dvs_synth clips, 320x180, 20 s at 30 fps: seeds 1-3 of every profile (the held-out evaluation
# uses seeds 101-103). Flows are computed from the videos by dvs_train and cached.
data=()
for p in still walking running panning driving parallax; do
  for s in 1 2 3; do
    dir=train/${p}_$s
    if [[ ! -f $dir/$p/synth.json ]]; then
      echo "rendering $dir" >&2
      "$synth" -y --profile "$p" --seed "$s" --width 320 --height 180 --duration 20 --out "$dir" >/dev/null
    fi
    data+=(--paper "$dir/$p")
  done
done

"$train" "${data[@]}" --flow-size 60x34 --lstm-hidden 128,128 --fc-hidden 64 \
  --stages 1500,2500,1500 --centring 100 --centring-sigma 10 --flow-weight 10 --seed 1 --threads 1 \
  --checkpoint-every 500 --out dvs_default.dvsw
echo "trained: $work/dvs_default.dvsw (+ .csv log, .png loss plot)"
