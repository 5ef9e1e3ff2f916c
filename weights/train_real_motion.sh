#!/usr/bin/env bash
# Trains the model from scratch on the real-motion data set of issue 13 (the train split of
# bench/real_motion/render_clips.sh: real hand-held gyro recordings over several scenes, the
# phone capture's driving motion, and the synthetic profiles), with the hyper-parameters of
# weights/train_default.sh. The val split's recordings are never read. One thread, deterministic.
#
# usage: weights/train_real_motion.sh [BUILD_DIR] [WORK_DIR] [OUT.dvsw]
#   env EXTRA="..." appends dvs_train options (they override the ones below)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$here/build}" && pwd)
work=${2:-/tmp/dvs-real-motion}
out=${3:-$work/dvs_real_motion.dvsw}
train=$build/tools/dvs_train
[[ -x $train ]] || { echo "train_real_motion.sh: $train not built" >&2; exit 2; }
bash "$here/bench/real_motion/render_clips.sh" "$build" "$work"
data=()
for d in "$work"/train/*/; do
  name=$(basename "$d")
  data+=(--paper "$d$name")
done
echo "train_real_motion.sh: ${#data[@]} / 2 clips" >&2
# shellcheck disable=SC2086
"$train" "${data[@]}" --flow-size 60x34 --lstm-hidden 128,128 --fc-hidden 64 \
  --stages 1500,2500,1500 --centring 100 --centring-sigma 10 --flow-weight 10 --seed 1 --threads 1 \
  --checkpoint-every 500 --flow-cache "$work/flow-cache" --out "$out" ${EXTRA:-}
echo "trained: $out (+ .csv log, .png loss plot)"
