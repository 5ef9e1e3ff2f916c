#!/usr/bin/env bash
# Issue 30 item 1: where the default model's virtual camera meets the crop limit on action-camera
# walking motion, against the online Gaussian and the EIS at the same 400 ms look-ahead.
#   1. dvs_synth renders clips with known truth, 30 fps, 9 s: at 1280x720 the real hand-held
#      walking gyro of tests/data/gopro-gpmf/hero7.mp4 (GPMF, read from the MP4) and the
#      parametric walking and running profiles (seed 101), each at a 100 deg horizontal FOV
#      (W/f 2.3835) and at the issue's 1080p test geometry (focal 1400 at 1920 px, W/f 1.3714,
#      69 deg); and at the training data's geometry (640x360, W/f 1.27) the walking and panning
#      profiles and a phone take of the train split;
#   2. dvs_run stabilizes each with the default model, --predictor gaussian (400 ms, sigma 300)
#      and --predictor exponential (the EIS), at zoom 1.15 (kept FOV 0.87), writing --path-csv;
#   3. dvs_limit_diagnosis measures each path against the crop limit, training's protrusion band
#      and the true intended path, and plots real, intended, virtual and the limit band per axis
#      (OUT/CLIP_METHOD.png, the frames at the limit marked), with the tables in OUT/CLIP.md.
# About 3 min of CPU on one core (clips and runs are kept in WORK_DIR and reused).
#
# usage: bench/real_motion/limit_diagnosis.sh [BUILD_DIR] [WORK_DIR] [OUT_DIR]
#   defaults: build, /tmp/dvs-limit-diagnosis, WORK_DIR/out; env SHARED (../shared)
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$here/build}" && pwd)
work=${2:-/tmp/dvs-limit-diagnosis}
out=${3:-$work/out}
for t in tools/dvs_synth tools/dvs_run bench/real_motion/dvs_limit_diagnosis; do
  [[ -x $build/$t ]] || { echo "limit_diagnosis.sh: $build/$t not built" >&2; exit 2; }
done
zoom=1.15
mkdir -p "$work/clips" "$work/runs" "$out"
declare -A flags=(
  [default]=""
  [gaussian]="--predictor gaussian --gaussian-lookahead-ms 400 --gaussian-sigma-ms 300"
  [eis]="--predictor exponential"
)
# One clip: name, W, H, W/f, readout ms, then the motion's dvs_synth options. Renders it (once),
# stabilizes it three ways and writes OUT/NAME.md and OUT/NAME_METHOD.png.
diagnose() {
  local name=$1 w=$2 h=$3 wf=$4 readout=$5
  shift 5
  local dir=$work/clips/$name focal
  focal=$(awk -v w="$w" -v r="$wf" 'BEGIN { printf "%.4f", w / r }')
  if [[ ! -f $dir/synth.json ]]; then
    "$build/tools/dvs_synth" --out "$work/clips" --name "$name" "$@" --width "$w" --height "$h" \
      --width-over-focal "$wf" --readout-ms "$readout" --fps 30 --seed 101 -y >&2
  fi
  local args=() m csv
  for m in default gaussian eis; do
    csv=$work/runs/${name}_$m.csv
    # shellcheck disable=SC2086
    "$build/tools/dvs_run" "$dir/$name.mp4" -o "$work/runs/${name}_$m.mp4" --path-csv "$csv" \
      --focal "$focal" --zoom $zoom ${flags[$m]} -y 2>&1 | grep -v ETA >&2 || true
    [[ -s $csv ]] || { echo "limit_diagnosis.sh: dvs_run wrote no $csv" >&2; exit 1; }
    args+=(--method "$m=$csv")
  done
  "$build/bench/real_motion/dvs_limit_diagnosis" "${args[@]}" --width "$w" --height "$h" \
    --focal "$focal" --zoom $zoom --intended "$dir/intended_per_frame.csv" \
    --camera "$dir/camera.csv" --title "$name, W/f $wf" --plot-prefix "$out/$name" \
    --summary "$out/$name.md"
}

# Action-camera geometry, 1280x720, 8 ms readout. The HERO7's log spans 10.96 s; a clip needs
# 1 s of it either side.
hero7=$here/tests/data/gopro-gpmf/hero7.mp4
for wf in 2.3835 1.3714; do
  diagnose "hero7-walk-wf$wf" 1280 720 $wf 8 --gyro-log "$hero7" --duration 8.9
  diagnose "walking-wf$wf" 1280 720 $wf 8 --profile walking --duration 9
  diagnose "running-wf$wf" 1280 720 $wf 8 --profile running --duration 9
done
# The training data's geometry (render_clips.sh: 640x360, W/f 1.27, 20 ms readout): the
# parametric walking and panning profiles, and a real-gyro phone take of the train split when
# ../shared/data/real-gyro is there.
diagnose train-walking 640 360 1.27 20 --profile walking --duration 9
diagnose train-panning 640 360 1.27 20 --profile panning --duration 9
steady=${SHARED:-$here/../shared}/data/real-gyro/steady_06.gcsv
[[ -f $steady ]] && diagnose train-steady_06 640 360 1.27 20 --gyro-log "$steady" --duration 9
echo "limit_diagnosis.sh: wrote $out/*.md and the plots" >&2
