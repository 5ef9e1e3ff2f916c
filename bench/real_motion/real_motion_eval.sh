#!/usr/bin/env bash
# The real-motion evaluation of issue 13, in one script:
#  1. renders the data set (render_clips.sh: real hand-held gyro recordings over several scenes,
#     split by recording, plus the synthetic profiles);
#  2. path half (dvs_path_sweep): the causal EIS and the online Gaussian (at 0.4 s, the model's
#     look-ahead, and at 1 s) tuned on the train split, then none, the default EIS, the tuned
#     ones, the offline Gaussian and each learned model (full, sensor-only, zero flow) on the val
#     split over a zoom sweep with the crop limit: jitter against the FOV actually kept, as tables
#     and PNG curves; noise-free;
#  3. image half at ZOOM: every method rendered (dvs_run for the learned model and the default
#     EIS, dvs_render_path for the baselines, ffmpeg's vidstab in two passes at the same crop) on
#     the val real-motion and parallax clips and on the bundled real sample, scored by dvs_eval at
#     640 px (stability, high-frequency image motion), with each score's noise measured by
#     re-rendering the learned path rotated by a constant 0.001 deg (yaw, roll): a constant
#     offset leaves the path's jitter unchanged, so what the score moves is its noise.
#
# usage: bench/real_motion/real_motion_eval.sh [BUILD_DIR] [WORK_DIR] [OUT_DIR]
# env:   WEIGHTS="label=FILE ..." learned models (default: default=weights/dvs_default.dvsw)
#        ZOOM (1.15) for the image half; IMAGE=0 skips the image half; VIDSTAB=0 skips vidstab;
#        FRAMES (300): frames scored per clip by dvs_eval; IMAGE_CLIPS: only these clips
#        (names, e.g. "steady_09 phone-sample"); PATH_SWEEP=0 reuses OUT/path from a previous run
#        (corrupted_gyro_sweep.sh's clean folder will do); SWEEP_ARGS: more dvs_path_sweep options
#        (e.g. "--eis-lookaheads 0,0.2,0.4,0.6,0.8,1" for a 1 s model)
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$here/build}" && pwd)
work=${2:-/tmp/dvs-real-motion}
out=${3:-$work/eval}
zoom=${ZOOM:-1.15}
weights=${WEIGHTS:-default=$here/weights/dvs_default.dvsw}
for t in tools/dvs_synth tools/dvs_run tools/dvs_eval bench/real_motion/dvs_path_sweep \
         bench/real_motion/dvs_render_path; do
  [[ -x $build/$t ]] || { echo "real_motion_eval.sh: $build/$t not built" >&2; exit 2; }
done
mkdir -p "$out"
bash "$here/bench/real_motion/render_clips.sh" "$build" "$work"

# shellcheck source=sweep_clips.sh
source "$here/bench/real_motion/sweep_clips.sh"
sweep_clips "$work"
methods=(--method none --method eis:0.4:0.4 --method gaussian:0.5)
for lw in $weights; do
  label=${lw%%=*} file=${lw#*=}
  methods+=(--method "learned:$label:$file:full" --method "learned:$label-sensor:$file:sensor"
            --method "learned:$label-zeroflow:$file:zeroflow")
done
if [[ ${PATH_SWEEP:-1} == 1 ]]; then
  # shellcheck disable=SC2086
  "$build/bench/real_motion/dvs_path_sweep" "${clips[@]}" "${methods[@]}" \
    --gauss-lookaheads 0.4,1 ${SWEEP_ARGS:-} --flow-cache "$work/flow-cache" -o "$out/path"
fi
tuned=$(sed -n 's/.*\*\*eis:\([0-9.]*:[0-9.]*\)\*\*.*/\1/p' "$out/path/summary.md")
online=$(sed -n 's/.*tuned the same way: gaussian:\([0-9.]*:0.4\) .*/\1/p' "$out/path/summary.md")
# The online Gaussian tuned at 1 s, when the sweep tuned one (a 1 s model's own-latency match).
online1=$(grep -o 'gaussian:[0-9.]*:1 (' "$out/path/summary.md" | head -1 | sed 's/gaussian:\(.*\) (/\1/')
echo "real_motion_eval: tuned EIS $tuned, online Gaussian $online${online1:+, at 1 s $online1}" >&2
[[ ${IMAGE:-1} == 1 ]] || exit 0

# ---- image half ----
have_vidstab=0
if [[ ${VIDSTAB:-1} == 1 ]] && command -v ffmpeg >/dev/null &&
   [[ $(ffmpeg -hide_banner -filters 2>/dev/null) == *vidstabdetect* ]]; then
  have_vidstab=1
fi
img=$out/image
mkdir -p "$img"
rows=$img/rows.tsv
: >"$rows"
score() {  # clip method input output
  local json=$img/$1/$2.json
  "$build/tools/dvs_eval" -y --input "$3" --stabilized "$4" --width 640 --image-motion --zoom "$zoom" \
    --max-frames "${FRAMES:-300}" --label "$2" --json "$json" >/dev/null
  printf '%s\t%s\t%s\n' "$1" "$2" "$json" >>"$rows"
}
image_clip() {  # clip video dataset run_args...
  local clip=$1 video=$2 dataset=$3
  shift 3
  if [[ -n ${IMAGE_CLIPS:-} && " $IMAGE_CLIPS " != *" $clip "* ]]; then
    return 0
  fi
  local d=$img/$clip
  mkdir -p "$d"
  echo "real_motion_eval: image half, $clip" >&2
  local first=1
  for lw in $weights; do
    local label=${lw%%=*} file=${lw#*=}
    "$build/tools/dvs_run" "$@" -o "$d/$label.mp4" -y --quiet --weights "$file" --zoom "$zoom" \
      --path-csv "$d/$label.csv" >/dev/null
    score "$clip" "$label" "$video" "$d/$label.mp4"
    "$build/tools/dvs_run" "$@" -o "$d/$label-sensor.mp4" -y --quiet --weights "$file" \
      --sensor-only --zoom "$zoom" >/dev/null
    score "$clip" "$label-sensor" "$video" "$d/$label-sensor.mp4"
    if [[ $first == 1 ]]; then  # noise of the scores: the first model's path, re-rendered
      first=0
      local r=$build/bench/real_motion/dvs_render_path
      "$r" -i "$video" --dataset "$dataset" --path "$d/$label.csv" --zoom "$zoom" -y \
        -o "$d/noise_base.mp4" >/dev/null
      score "$clip" noise_base "$video" "$d/noise_base.mp4"
      for axis in y z; do
        "$r" -i "$video" --dataset "$dataset" --path "$d/$label.csv" --zoom "$zoom" -y \
          --perturb-deg 0.001 --perturb-axis $axis -o "$d/noise_$axis.mp4" >/dev/null
        score "$clip" "noise_$axis" "$video" "$d/noise_$axis.mp4"
      done
    fi
  done
  "$build/tools/dvs_run" "$@" -o "$d/eis-default.mp4" -y --quiet --predictor exponential \
    --zoom "$zoom" >/dev/null
  score "$clip" eis-default "$video" "$d/eis-default.mp4"
  local ms=(none "eis:$tuned" "gaussian:$online" gaussian:0.5)
  [[ -n $online1 ]] && ms+=("gaussian:$online1")
  for m in "${ms[@]}"; do
    local name=${m/eis:$tuned/eis-tuned}
    [[ -n $online1 ]] && name=${name/gaussian:$online1/gaussian-online-1s-tuned}
    name=${name/gaussian:$online/gaussian-online-tuned}
    name=${name/:/-}
    "$build/bench/real_motion/dvs_render_path" -i "$video" --dataset "$dataset" --method "$m" \
      --zoom "$zoom" -y -o "$d/$name.mp4" >/dev/null
    score "$clip" "$name" "$video" "$d/$name.mp4"
  done
  if [[ $have_vidstab == 1 ]]; then
    local pct
    pct=$(awk -v z="$zoom" 'BEGIN{printf "%.1f", (z - 1) * 100}')
    ffmpeg -hide_banner -loglevel error -y -i "$video" \
      -vf vidstabdetect=shakiness=5:result="$d/vidstab.trf" -f null -
    ffmpeg -hide_banner -loglevel error -y -i "$video" \
      -vf vidstabtransform=input="$d/vidstab.trf":smoothing=15:optzoom=0:zoom="$pct" \
      -c:v libx264 -preset veryfast -crf 20 "$d/vidstab.mp4"
    score "$clip" vidstab "$video" "$d/vidstab.mp4"
  fi
}
for n in "${val_real[@]}" "${val_parallax[@]}"; do
  dir=$work/val/$n/$n
  image_clip "$n" "$dir/$n.mp4" "$dir" --paper "$dir"
done
sample=$here/tests/data/phone-sample
image_clip phone-sample "$sample/sample.mp4" "$sample/sample.sensors.csv" "$sample/sample.mp4"
python3 "$here/bench/real_motion/image_summary.py" "$rows" >"$img/summary.md"
cat "$out/path/summary.md" "$img/summary.md" >"$out/report.md"
echo "real_motion_eval: report in $out/report.md, curves in $out/path/*.png" >&2
