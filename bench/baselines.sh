#!/usr/bin/env bash
# Side-by-side comparison of stabilizers on dvs_synth clips covering every motion profile:
# unstabilized input, the gyro-only baselines (causal exponential = classic EIS, offline Gaussian),
# ffmpeg's vidstab (two passes) and, once it exists, the learned model. Prints one table: the
# docs/architecture.md §7 metrics, the residual against the true intended path (where the method
# reports its camera path) and frames per second of the stabilization step (decode + stabilize + encode).
#
# usage: bench/baselines.sh [BUILD_DIR] [OUT_DIR]
# environment: DURATION (s, 4), WIDTH (960), HEIGHT (540), FPS (30), SEED (101),
#              PROFILES ("still walking running panning driving parallax"), EVAL_WIDTH (640),
#              MODELS ("learned=weights/dvs_default.dvsw": space-separated LABEL=WEIGHTS pairs, each
#              run through dvs_run; "none" skips dvs_run), RUN_ZOOM (1.15),
#              RUN_ARGS (extra dvs_run options for every learned model),
#              LEARNED_CMD: command template replacing the learned row, see the hook below.
# The learned model and a second causal-exponential row ("eis-run") both go through dvs_run with
# the same zoom and crop limit, so their stability is compared at an equal field of view.
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
out=${2:-/tmp/dvs-baselines}
duration=${DURATION:-4}
width=${WIDTH:-960}
height=${HEIGHT:-540}
fps=${FPS:-30}
seed=${SEED:-101}  # held out: the default weights were trained on seeds 1-3
profiles=${PROFILES:-"still walking running panning driving parallax"}
eval_width=${EVAL_WIDTH:-640}
synth=$build/tools/dvs_synth
run=$build/tools/dvs_run
models=${MODELS:-learned=$here/weights/dvs_default.dvsw}
run_zoom=${RUN_ZOOM:-1.15}
read -r -a run_args <<<"${RUN_ARGS:-}"
evaluate=$build/tools/dvs_eval
for t in "$synth" "$evaluate"; do
  [[ -x $t ]] || { echo "baselines.sh: $t not built (cmake --build $build --target dvs_synth dvs_eval)" >&2; exit 2; }
done
have_vidstab=0
# (No `| grep -q` here: with pipefail, grep's early exit would fail ffmpeg with SIGPIPE.)
if command -v ffmpeg >/dev/null && [[ $(ffmpeg -hide_banner -filters 2>/dev/null) == *vidstabdetect* ]]; then
  have_vidstab=1
fi
mkdir -p "$out"
rows=$out/rows.tsv
: >"$rows"

now() { date +%s.%N; }
frames_of() { grep -o '"frames": [0-9]*' "$1" | head -1 | grep -o '[0-9]*'; }

# evaluate LABEL CLIPDIR OUTPUT_VIDEO SECONDS [PATH_CSV]
evaluate_one() {
  local label=$1 dir=$2 video=$3 seconds=$4 path=${5:-}
  local json=$out/$(basename "$dir")_$label.json
  local extra=()
  if [[ -n $path ]]; then
    extra=(--truth "$dir/intended.csv" --path "$path" --focal "$(grep -o '"fx": [0-9.e+-]*' "$dir/synth.json" | grep -o '[0-9.e+-]*$')")
  fi
  "$evaluate" -y --input "$dir/$(basename "$dir").mp4" --stabilized "$video" --label "$label" \
    --width "$eval_width" --json "$json" "${extra[@]}" >/dev/null
  local n
  n=$(frames_of "$dir/synth.json")
  python3 - "$json" "$(basename "$dir")" "$label" "$seconds" "$n" >>"$rows" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
clip, label, seconds, n = sys.argv[2], sys.argv[3], float(sys.argv[4]), int(sys.argv[5])
f = lambda v, fmt="%.3f": "-" if v is None else fmt % v
fps = "-" if seconds <= 0 else "%.1f" % (n / seconds)
print("\t".join([clip, label, f(j["stability"]), f(j["distortion"]), f(j["fov_ratio"]),
                 f(j["correlation"]), f(j.get("residual_hf_rms_deg"), "%.4f"),
                 f(j.get("residual_hf_rms_px"), "%.2f"), str(j["frames_failed"]) + "/" + str(j["pairs_failed"]), fps]))
PY
}

for p in $profiles; do
  dir=$out/$p
  rm -rf "$dir" "$out/results/$p"  # a stale second video would confuse the dataset reader
  echo "== $p: rendering ${duration}s ${width}x${height}@${fps}" >&2
  "$synth" -y --out "$out" --profile "$p" --seed "$seed" --width "$width" --height "$height" \
    --fps "$fps" --duration "$duration" >&2
  input=$dir/$p.mp4
  # Results live beside the clip folder: the dataset reader wants exactly one video in it.
  res=$out/results/$p
  mkdir -p "$res"

  # Unstabilized: the input scored as its own output; its camera path is the real one.
  evaluate_one unstabilized "$dir" "$input" 0 "$dir/camera.csv"

  for m in exponential gaussian; do
    t0=$(now)
    "$evaluate" -y --stabilize "$m" --input "$input" --dataset "$dir" --output "$res/$m.mp4" \
      --path-out "$res/$m.path.csv" >&2
    t1=$(now)
    evaluate_one "$m" "$dir" "$res/$m.mp4" "$(echo "$t1 - $t0" | bc -l)" "$res/$m.path.csv"
  done

  if [[ $have_vidstab == 1 ]]; then
    t0=$(now)
    ffmpeg -hide_banner -loglevel error -y -i "$input" \
      -vf vidstabdetect=result="$res/vidstab.trf" -f null - 
    ffmpeg -hide_banner -loglevel error -y -i "$input" \
      -vf vidstabtransform=input="$res/vidstab.trf":smoothing=15:zoom=5 -c:v libx264 -preset veryfast \
      "$res/vidstab.mp4"
    t1=$(now)
    evaluate_one vidstab "$dir" "$res/vidstab.mp4" "$(echo "$t1 - $t0" | bc -l)"
  fi

  # dvs_run: the same pipeline and crop limit for EIS and the learned model. dvs_eval reads its
  # path CSV (frame, t_ns, real and virtual poses) as written and takes the virtual poses.
  run_one() {
    local label=$1
    shift
    t0=$(now)
    "$run" "$input" -o "$res/$label.mp4" -y --paper "$dir" --zoom "$run_zoom" --quiet \
      --path-csv "$res/$label.run.csv" "$@" >&2
    t1=$(now)
    evaluate_one "$label" "$dir" "$res/$label.mp4" "$(echo "$t1 - $t0" | bc -l)" "$res/$label.run.csv"
  }
  if [[ -x $run && $models != none ]]; then
    run_one eis-run --predictor exponential
    if [[ -z ${LEARNED_CMD:-} ]]; then
      for m in $models; do
        run_one "${m%%=*}" --weights "${m#*=}" "${run_args[@]}"
      done
    fi
  fi

  # ---- HOOK: the learned model -------------------------------------------------------------
  # Set LEARNED_CMD to a command template; {input} {dataset} {output} {path} are substituted, e.g.
  #   LEARNED_CMD='build/tools/dvs_run --video {input} --dataset {dataset} --out {output} --path-out {path}'
  # (the option names are dvs_run's to define). Its path CSV (t_ns,qx,qy,qz,qw per frame) makes
  # the residual against the truth appear in the table.
  if [[ -n ${LEARNED_CMD:-} ]]; then
    # (LEARNED_CMD replaces the MODELS rows.)
    cmd=${LEARNED_CMD//\{input\}/$input}
    cmd=${cmd//\{dataset\}/$dir}
    cmd=${cmd//\{output\}/$res/learned.mp4}
    cmd=${cmd//\{path\}/$res/learned.path.csv}
    t0=$(now)
    eval "$cmd" >&2
    t1=$(now)
    path_arg=""
    [[ -f $res/learned.path.csv ]] && path_arg=$res/learned.path.csv
    evaluate_one learned "$dir" "$res/learned.mp4" "$(echo "$t1 - $t0" | bc -l)" $path_arg
  fi
  # ------------------------------------------------------------------------------------------
done

{
  printf "clip\tmethod\tstability\tdistortion\tfov\tcorrelation\tres_hf_deg\tres_hf_px\tfailed(f/p)\tfps\n"
  cat "$rows"
} | column -t -s $'\t'
echo "(per-clip JSON reports in $out; fps = frames / wall time of decode + stabilize + encode on this machine)"
