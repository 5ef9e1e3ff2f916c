#!/usr/bin/env bash
# The held-out evaluation recorded in weights/README.md: dvs_synth clips that no model was trained
# on (seeds 101-108 by default; the default weights train on seeds 1-3), every motion profile,
# 320x180 (WIDTH x HEIGHT), 8 s. Every method runs through dvs_run at the same zoom and crop
# limit: the causal exponential EIS ("eis") and each model of MODELS. dvs_eval scores each output
# against its input at the clips' width, with the true intended path. The table gives, per
# profile and method, the mean stability, its paired difference from eis (mean ± standard error
# over seeds, and on how many seeds it is higher), the mean FOV ratio, the mean high-frequency
# residual against the truth, and the mean path stability (the same score on the method's ideal
# views: no matcher error).
#
# usage: weights/eval_default.sh [BUILD_DIR] [WORK_DIR]
# environment: SEEDS ("101 102 103 104 105 106 107 108"),
#              PROFILES ("still walking running panning driving parallax"),
#              MODELS ("learned=weights/dvs_default.dvsw": space-separated LABEL=WEIGHTS pairs),
#              JOBS (2: clips evaluated at once), WIDTH x HEIGHT (320 x 180: the clips' size and
#              dvs_eval's working width; larger clips lower the matcher's error).
#              About 10 s per 320x180 clip and method on one core.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$here/build}" && pwd)
work=${2:-/tmp/dvs-eval-default}
seeds=${SEEDS:-"101 102 103 104 105 106 107 108"}
profiles=${PROFILES:-"still walking running panning driving parallax"}
models=${MODELS:-learned=$here/weights/dvs_default.dvsw}
jobs=${JOBS:-2}
width=${WIDTH:-320}
height=${HEIGHT:-180}
synth=$build/tools/dvs_synth
run=$build/tools/dvs_run
evaluate=$build/tools/dvs_eval
for t in "$synth" "$run" "$evaluate"; do
  [[ -x $t ]] || { echo "eval_default.sh: $t not built (cmake --build $build)" >&2; exit 2; }
done
methods=(eis)
declare -A weights_of
for m in $models; do
  label=${m%%=*}
  file=${m#*=}
  [[ $label != "$m" && -n $label && -f $file ]] || {
    echo "eval_default.sh: MODELS entry '$m' is not LABEL=WEIGHTS with an existing file" >&2
    exit 2
  }
  methods+=("$label")
  weights_of[$label]=$file
done
mkdir -p "$work"

# one_clip SEED PROFILE: render (once), run every method, score it; one JSON per method.
one_clip() {
  local seed=$1 p=$2 dir=$work/${2}_$1
  if [[ ! -f $dir/$p/synth.json ]]; then
    "$synth" -y --profile "$p" --seed "$seed" --width "$width" --height "$height" --duration 8 --out "$dir" \
      >/dev/null
  fi
  local clip=$dir/$p fx
  fx=$(grep -o '"fx": [0-9.e+-]*' "$clip/synth.json" | grep -o '[0-9.e+-]*$')
  for label in "${methods[@]}"; do
    local o=$dir/$label predictor=(--predictor exponential)
    [[ $label == eis ]] || predictor=(--weights "${weights_of[$label]}")
    "$run" "$clip/$p.mp4" -o "$o.mp4" -y --paper "$clip" --quiet --path-csv "$o.run.csv" \
      "${predictor[@]}" >"$o.run.log" 2>&1 || { cat "$o.run.log" >&2; return 1; }
    # dvs_eval reads dvs_run's path CSV as written (its virtual poses).
    "$evaluate" -y --input "$clip/$p.mp4" --stabilized "$o.mp4" --width "$width" --json "$o.json" \
      --truth "$clip/intended.csv" --path "$o.run.csv" --focal "$fx" >/dev/null
  done
  echo "  done: $p seed $seed" >&2
}

n=0
total=$(($(wc -w <<<"$seeds") * $(wc -w <<<"$profiles")))
echo "eval_default.sh: $total clips x ${#methods[@]} methods (${methods[*]}) in $work" >&2
for seed in $seeds; do
  for p in $profiles; do
    one_clip "$seed" "$p" &
    n=$((n + 1))
    if ((n % jobs == 0)); then wait -n || true; fi  # a failed clip shows as a missing JSON below
  done
done
wait || true
for seed in $seeds; do
  for p in $profiles; do
    for label in "${methods[@]}"; do
      [[ -f $work/${p}_$seed/$label.json ]] || { echo "eval_default.sh: missing $work/${p}_$seed/$label.json" >&2; exit 1; }
    done
  done
done

value() { grep -o "\"$2\": [-0-9.e+]*" "$1" | head -1 | grep -o '[-0-9.e+]*$'; }
echo "| profile | method | stability, mean | vs eis: mean diff ± s.e., seeds higher | FOV ratio | HF residual vs truth (deg) | path stability |"
echo "|---|---|---|---|---|---|---|"
for p in $profiles; do
  for label in "${methods[@]}"; do
    for seed in $seeds; do
      d=$work/${p}_$seed
      echo "$(value "$d/$label.json" stability) $(value "$d/eis.json" stability) $(value "$d/$label.json" fov_ratio) $(value "$d/$label.json" residual_hf_rms_deg) $(value "$d/$label.json" path_stability)"
    done | awk -v p="$p" -v l="$label" '
      { s += $1; d[NR] = $1 - $2; ds += d[NR]; f += $3; r += $4; ps += $5; up += ($1 > $2) }
      END {
        n = NR; m = ds / n; v = 0
        for (i = 1; i <= n; ++i) v += (d[i] - m) ^ 2
        se = n > 1 ? sqrt(v / (n - 1) / n) : 0
        cmp = l == "eis" ? "–" : sprintf("%+.3f ± %.3f, %d/%d", m, se, up, n)
        printf "| %s | %s | %.3f | %s | %.4f | %.3f | %.3f |\n", p, l, s / n, cmp, f / n, r / n, ps / n
      }'
  done
done
