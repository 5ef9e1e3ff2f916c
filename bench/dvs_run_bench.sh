#!/usr/bin/env bash
# dvs_run end to end (decode + stabilize + encode) on a 1080p30 synthetic clip against ffmpeg
# vidstab's two passes (vidstabdetect, then vidstabtransform) on the same clip; medians of RUNS
# runs each. Also reports dvs_run's per-stage profile and peak RSS.
#
# usage: bench/dvs_run_bench.sh [BUILD_DIR] [RUNS] [DURATION_S]
#   BUILD_DIR   a Release build with tools (default: build)
#   RUNS        runs per tool, the median is reported (default 3)
#   DURATION_S  length of the dvs_synth clip (default 10)
# Targets (issue 7): dvs_run >= 30 fps with defaults on a 2-core machine, and >= 2x vidstab.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
runs=${2:-3}
duration=${3:-10}
work=${DVS_BENCH_DIR:-/tmp/dvs_run_bench}
mkdir -p "$work"
name=walk1080_${duration}s
clip="$work/$name/$name.mp4"
if [ ! -f "$clip" ]; then
  "$build/tools/dvs_synth" --out "$work" --name "$name" --duration "$duration" >/dev/null
fi
frames=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames \
  -of csv=p=0 "$clip")

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
now() { date +%s.%N; }

echo "clip: $clip ($frames frames 1920x1080)"
echo "machine: $(nproc) cores; load average before: $(cut -d' ' -f1-3 /proc/loadavg)"

dvs_times=()
for i in $(seq "$runs"); do
  t0=$(now)
  "$build/tools/dvs_run" "$clip" -o "$work/dvs_out.mp4" --quiet --profile 2>"$work/dvs_run.log"
  t1=$(now)
  dvs_times+=("$(echo "$t1 - $t0" | bc -l)")
done
grep -A1 "profile" "$work/dvs_run.log" || true
rss=""
if [ -x /usr/bin/time ]; then
  /usr/bin/time -v "$build/tools/dvs_run" "$clip" -o "$work/dvs_out.mp4" --quiet 2>"$work/time.log"
  rss=$(awk -F: '/Maximum resident/ {gsub(/ /, "", $2); print $2}' "$work/time.log")
fi

vs_times=()
for i in $(seq "$runs"); do
  t0=$(now)
  ffmpeg -v error -y -i "$clip" -vf vidstabdetect=result="$work/transforms.trf" -f null -
  ffmpeg -v error -y -i "$clip" -vf vidstabtransform=input="$work/transforms.trf" \
    -c:v mpeg4 -q:v 3 "$work/vidstab_out.mp4"
  t1=$(now)
  vs_times+=("$(echo "$t1 - $t0" | bc -l)")
done

dvs_s=$(printf '%s\n' "${dvs_times[@]}" | median)
vs_s=$(printf '%s\n' "${vs_times[@]}" | median)
dvs_fps=$(echo "$frames / $dvs_s" | bc -l)
vs_fps=$(echo "$frames / $vs_s" | bc -l)
printf '%-28s %8s %8s\n' "tool (median of $runs)" "s" "fps"
printf '%-28s %8.2f %8.1f\n' "dvs_run (defaults)" "$dvs_s" "$dvs_fps"
printf '%-28s %8.2f %8.1f\n' "ffmpeg vidstab (2 passes)" "$vs_s" "$vs_fps"
printf 'dvs_run / vidstab throughput: %.2fx (target >= 2x); dvs_run target >= 30 fps\n' \
  "$(echo "$dvs_fps / $vs_fps" | bc -l)"
[ -n "$rss" ] && echo "dvs_run peak RSS: $rss kB"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
