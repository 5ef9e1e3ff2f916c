#!/usr/bin/env bash
# Trains one model of the issue-13 experiments in weights/README.md: weights/train_default.sh's
# recipe (60x34 flow, LSTM 128/128, FC 64, stages 1500/2500/1500, centring 100 / sigma 10, flow
# weight 10, one thread) on render_clips.sh's 640x360 train split, with --clip-grad 10, plus
# whatever is given after NAME (e.g. --wd 0 --gyro-corrupt ...,prob=0.25 --seed 3). About 9
# minutes on one core for the synthetic clips, 13-18 with the real-gyro ones (flows cached in
# WORK_DIR/flow-cache, shared with the sweeps). weights/train_real_motion.sh is the DATA=all set
# without --clip-grad, the clips in another order (the 2026-12-17 retrain).
#
# usage: bench/real_motion/train_recipe.sh BUILD_DIR WORK_DIR NAME [dvs_train options...]
#   env DATA=synthetic (the 18 synthetic clips, as every recipe in weights/README.md up to the
#       tenth session) | all (every train clip: the real-gyro takes, the phone capture and the
#       synthetic clips)
# Writes WORK_DIR/models/NAME.dvsw (+ .csv, .png, .ckpt, and the console log NAME.log).
# WORK_DIR is render_clips.sh's folder (rendered first if missing).
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
if [[ $# -lt 3 ]]; then
  sed -n 2,15p "$0" >&2
  exit 2
fi
build=$(cd "$1" && pwd)
work=$2
name=$3
shift 3
train=$build/tools/dvs_train
[[ -x $train ]] || { echo "train_recipe.sh: $train not built" >&2; exit 2; }
case ${DATA:-synthetic} in
  synthetic | all) ;;
  *) echo "train_recipe.sh: DATA must be synthetic or all, got '$DATA'" >&2; exit 2 ;;
esac
bash "$here/bench/real_motion/render_clips.sh" "$build" "$work"
work=$(cd "$work" && pwd)

data=()
for p in still walking running panning driving parallax; do
  for s in 1 2 3; do
    data+=(--paper "$work/train/${p}_$s/${p}_$s")
  done
done
if [[ ${DATA:-synthetic} == all ]]; then
  for dir in "$work"/train/*/; do
    clip=$(basename "$dir")
    [[ $clip =~ ^(still|walking|running|panning|driving|parallax)_[0-9]+$ ]] && continue
    data+=(--paper "$dir$clip")
  done
fi
for d in "${data[@]}"; do
  [[ $d == --paper || -f $d/synth.json ]] || { echo "train_recipe.sh: $d is not a rendered clip" >&2; exit 2; }
done

mkdir -p "$work/models"
cd "$work"
"$train" "${data[@]}" --flow-size 60x34 --lstm-hidden 128,128 --fc-hidden 64 \
  --stages 1500,2500,1500 --centring 100 --centring-sigma 10 --flow-weight 10 --threads 1 \
  --checkpoint-every 500 --clip-grad 10 --flow-cache "$work/flow-cache" "$@" \
  --out "models/$name.dvsw" 2>&1 |
  tee "models/$name.log"
echo "train_recipe.sh: $work/models/$name.dvsw" >&2
