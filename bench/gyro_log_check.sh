#!/usr/bin/env bash
# A real-motion check of the conventions end to end, as a user would run it: dvs_synth renders a
# clip driven by a real gyro recording (default: the phone capture's, with its calibration) and
# writes its Gyroflow .gcsv; dvs_run stabilizes it from that .gcsv with its defaults (plus
# --focal, since a .gcsv holds no intrinsics) and with the EIS; dvs_eval scores each against the
# true intended path and measures the high-frequency image motion of input and output from the
# pictures (640 px, output at the input's scale); the real path dvs_run recovered is compared
# with the renderer's true camera path frame by frame.
#
# usage: bench/gyro_log_check.sh [BUILD_DIR] [WORK_DIR]
#   GYRO_LOG (../shared/data/phone-capture-20200109), GYRO_CALIBRATION
#   (tests/data/phone/phone-capture-20200109.calib.txt), WIDTH x HEIGHT (1920x1080), DURATION (8),
#   SYNTH_ARGS (more dvs_synth options, e.g. "--gyro-noise 0": the logged gyro then is the exact
#   camera, and the real-path comparison shows the conventions alone; with the default 0.003 rad/s
#   white noise the integrated noise is in it too)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$here/build}" && pwd)
work=${2:-$(mktemp -d)}
log=${GYRO_LOG:-$here/../shared/data/phone-capture-20200109}
cal=${GYRO_CALIBRATION:-$here/tests/data/phone/phone-capture-20200109.calib.txt}
width=${WIDTH:-1920}
height=${HEIGHT:-1080}
duration=${DURATION:-8}
name=realmotion
cal_args=()
[[ -n $cal ]] && cal_args=(--gyro-calibration "$cal")
"$build/tools/dvs_synth" -y --gyro-log "$log" "${cal_args[@]}" --width "$width" --height "$height" \
  --duration "$duration" --out "$work" --name "$name" --codec h264 ${SYNTH_ARGS:-} >&2
clip=$work/$name
fx=$(grep -o '"fx": [0-9.e+-]*' "$clip/synth.json" | grep -o '[0-9.e+-]*$')
echo "clip: $clip/$name.mp4 ${width}x$height, ${duration} s, focal $fx px (gyro: $log)"
for method in default eis; do
  args=()
  [[ $method == eis ]] && args=(--predictor exponential)
  # Only the .gcsv may be read: it is moved beside a copy of the video on its own.
  mkdir -p "$work/$method"
  ln -sf "$clip/$name.mp4" "$work/$method/$name.mp4"
  cp "$clip/$name.gcsv" "$work/$method/$name.gcsv"
  "$build/tools/dvs_run" "$work/$method/$name.mp4" -o "$work/$method/out.mp4" -y --focal "$fx" \
    --path-csv "$work/$method/path.csv" --quiet "${args[@]}" 2>"$work/$method/run.log"
  grep -m1 'sensors from' "$work/$method/run.log"
  echo "== $method"
  "$build/tools/dvs_eval" -y --input "$clip/$name.mp4" --stabilized "$work/$method/out.mp4" --width 640 \
    --truth "$clip/intended.csv" --path "$work/$method/path.csv" --focal "$fx" --zoom 1.15 \
    --image-motion --json "$work/$method/eval.json" | grep -E 'residual|image motion|stability'
  python3 - "$work/$method/path.csv" "$clip/camera.csv" <<'PY'
import bisect, csv, math, sys
path = list(csv.DictReader(open(sys.argv[1])))
cam = [l.strip().split(",") for l in open(sys.argv[2]) if l[0].isdigit()]
t = [int(r[0]) for r in cam]
def q(r): return [float(x) for x in r[1:5]]
def slerp(a, b, u):
    d = sum(x * y for x, y in zip(a, b))
    if d < 0: b, d = [-x for x in b], -d
    w = math.acos(min(1.0, d))
    if w < 1e-12: return a
    s = math.sin(w)
    return [(math.sin((1 - u) * w) * x + math.sin(u * w) * y) / s for x, y in zip(a, b)]
err = []
for r in path:
    tn = int(r["t_ns"]); i = bisect.bisect_left(t, tn)
    if i == 0 or i >= len(t): continue
    u = (tn - t[i - 1]) / (t[i] - t[i - 1])
    truth = slerp(q(cam[i - 1]), q(cam[i]), u)
    mine = [float(r[k]) for k in ("real_qx", "real_qy", "real_qz", "real_qw")]
    d = abs(sum(x * y for x, y in zip(truth, mine)))
    err.append(2 * math.degrees(math.acos(min(1.0, d))))
err.sort()
print("  real path vs the renderer's camera: median %.5f deg, max %.5f deg over %d frames"
      % (err[len(err) // 2], err[-1], len(err)))
PY
done
