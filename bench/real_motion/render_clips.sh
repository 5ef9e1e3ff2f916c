#!/usr/bin/env bash
# Renders the real-motion data set of issue 13: dvs_synth clips whose camera motion is a real
# hand-held gyro recording (../shared/data/real-gyro, the phone capture), over several scenes,
# split BY RECORDING into train and val, plus the synthetic profiles (train: seeds 1-3; val:
# parallax and walking seeds 101-102). Deterministic from the seeds. Scenes are the flower
# fixture, a frame of the real phone capture and photographs shipped by Debian's python3-skimage
# (BSD-3-Clause per /usr/share/doc/python3-skimage/copyright). Writes WORK/{train,val}/NAME/NAME.
#
# usage: bench/real_motion/render_clips.sh [BUILD_DIR] [WORK_DIR]
#   env SIZE=640x360 (frame size), SECONDS_MAX=40 (longest clip), SHARED=../shared
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$here/build}" && pwd)
work=${2:-/tmp/dvs-real-motion}
shared=$(cd "${SHARED:-$here/../shared}" && pwd)
size=${SIZE:-640x360}
w=${size%x*} h=${size#*x}
max_s=${SECONDS_MAX:-40}
synth=$build/tools/dvs_synth
[[ -x $synth ]] || { echo "render_clips.sh: $synth not built" >&2; exit 2; }
skimage=/usr/lib/python3/dist-packages/skimage/data
for f in rocket.jpg hubble_deep_field.jpg coffee.png astronaut.png motorcycle_left.png chelsea.png; do
  [[ -f $skimage/$f ]] || { echo "render_clips.sh: $skimage/$f missing (apt-get install python3-skimage)" >&2; exit 2; }
done
gyro=$shared/data/real-gyro
phone=$shared/data/phone-capture-20200109
phone_calib=$here/tests/data/phone/phone-capture-20200109.calib.txt
flower=""  # the default scene: the project fixture
phone_scene=$phone/frames/RE_frame-150.jpg

# One clip: split name log seconds scene seed [extra dvs_synth options...]
clip() {
  local split=$1 name=$2 log=$3 secs=$4 scene=$5 seed=$6
  shift 6
  local dir=$work/$split/$name
  [[ -f $dir/$name/synth.json ]] && return 0
  echo "render_clips: $split/$name" >&2
  rm -rf "$dir"
  local scene_opt=()
  [[ -n $scene ]] && scene_opt=(--scene "$scene")
  if [[ -n $log ]]; then
    "$synth" -y --gyro-log "$log" "$@" --name "$name" --seed "$seed" --width "$w" --height "$h" \
      --duration "$secs" --readout-ms 20 "${scene_opt[@]}" --codec h264 --out "$dir" >/dev/null
  else
    "$synth" -y --name "$name" --seed "$seed" --width "$w" --height "$h" --duration "$secs" \
      --readout-ms 20 "${scene_opt[@]}" --codec h264 --out "$dir" "$@" >/dev/null
  fi
}

secs() {  # min(log length - 3 s, max_s): dvs_synth needs a second of log beyond each end
  awk -F, -v m="$max_s" 'BEGIN{last=0} /^[0-9.]+,/{last=$1} END{s=int(last/1000)-3; if (s>m) s=m; print s}' "$1"
}

# Train split: six steady takes, the waving take and the driving capture, two scenes each.
scenes=("$skimage/rocket.jpg" "$skimage/hubble_deep_field.jpg" "$skimage/coffee.png"
        "$skimage/motorcycle_left.png" "$phone_scene" "$skimage/astronaut.png")
i=0
for take in steady_06 steady_10 steady_18 steady_25 steady_26 steady_28 coremotion_waving; do
  s=$(secs "$gyro/$take.gcsv")
  for k in 0 1; do
    scene=${scenes[$(( (i + k * 3) % ${#scenes[@]} ))]}
    clip train "${take}_s$k" "$gyro/$take.gcsv" "$s" "$scene" $((i * 2 + k + 1))
  done
  i=$((i + 1))
done
for k in 0 1; do
  clip train "phone_s$k" "$phone" "$max_s" "${scenes[$((k * 2))]}" $((40 + k)) \
    --gyro-calibration "$phone_calib"
done
# Synthetic profiles (train), as weights/train_default.sh uses them, at this size.
for p in still walking running panning driving parallax; do
  for s in 1 2 3; do
    clip train "${p}_$s" "" 20 "" "$s" --profile "$p"
  done
done

# Val split: other recordings only (never a clip of a training recording).
for take in steady_09 steady_19 steady_27 android_twist; do
  s=$(secs "$gyro/$take.gcsv")
  clip val "$take" "$gyro/$take.gcsv" "$s" "$skimage/chelsea.png" 101
done
for p in parallax walking; do
  for s in 101 102; do
    clip val "${p}_$s" "" 20 "${flower}" "$s" --profile "$p"
  done
done
echo "render_clips: done in $work" >&2
