#!/usr/bin/env bash
# dvs_run end to end (decode + stabilize + encode) on a 1080p30 synthetic H.264 clip, in one run
# and as medians of RUNS runs, against
#   - the floor: plain decode + libx264 encode with ffmpeg at the same preset and CRF (what any
#     stabilizer that re-encodes sits on),
#   - ffmpeg vidstab's two passes (vidstabdetect, then vidstabtransform + libx264 at the same
#     preset and CRF).
# dvs_run runs with the default (flow) model and with --sensor-only. The runs are interleaved
# (floor, dvs, dvs sensor-only, vidstab, then again) so that drift in machine load hits all alike.
#
# usage: bench/dvs_run_bench.sh [BUILD_DIR] [RUNS] [DURATION_S] [PRESETS]
#   BUILD_DIR   a Release build with tools (default: build)
#   RUNS        runs per tool and preset, the median is reported (default 3)
#   DURATION_S  length of the dvs_synth clip (default 10)
#   PRESETS     x264 presets to measure (default "ultrafast superfast veryfast faster medium")
# Environment: CRF (20), VIDSTAB_PRESETS ("veryfast", dvs_run's default; "" skips vidstab),
# TASKSET="taskset -c 0,1" pins every command
# (e.g. to measure 2 cores on a bigger machine), DVS_BENCH_DIR (/tmp/dvs_run_bench),
# BEFORE_DVS_RUN=path/to/an/older/dvs_run (and BEFORE_ARGS, e.g. "--weights FILE"): runs it too,
# interleaved with the others, as the "before" column of a before/after comparison.
# Targets (issue 15): dvs_run with the flow model >= 0.75x the floor at every preset, >= 60 fps
# with superfast, >= 4x vidstab's two passes.
set -euo pipefail
cd "$(dirname "$0")/.."
build=$(realpath "${1:-build}")
runs=${2:-3}
duration=${3:-10}
presets=${4:-"ultrafast superfast veryfast faster medium"}
crf=${CRF:-20}
pin=${TASKSET:-}
work=${DVS_BENCH_DIR:-/tmp/dvs_run_bench}
mkdir -p "$work"
name=walk1080h264_${duration}s
clip="$work/$name/$name.mp4"
if [ ! -f "$clip" ]; then
  "$build/tools/dvs_synth" -y --out "$work" --name "$name" --duration "$duration" --codec h264 \
    >/dev/null
fi
frames=$(ffprobe -v error -count_packets -select_streams v:0 -show_entries stream=nb_read_packets \
  -of csv=p=0 "$clip")

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
now() { date +%s.%N; }
# timed KEY CMD...: runs CMD, adds its wall time to T[KEY] and its CPU time (user + system, its
# children included) to C[KEY]. CPU time is the load-robust figure: on a shared machine the wall
# times of all columns stretch by the load, their CPU costs much less.
timed() {
  local key=$1 t0 t1 cpu
  shift
  t0=$(now)
  /usr/bin/time -f "%U %S" -o "$work/time.txt" $pin "$@"
  t1=$(now)
  cpu=$(awk '{print $1 + $2}' "$work/time.txt")
  T[$key]+="$(echo "$t1 - $t0" | bc -l) "
  C[$key]+="$cpu "
}
size_mb() { echo "scale=2; $(stat -c %s "$1") / 1000000" | bc -l; }

echo "clip: $clip ($frames frames 1920x1080, $(ffprobe -v error -select_streams v:0 \
  -show_entries stream=codec_name -of csv=p=0 "$clip"))"
echo "machine: $(nproc) cores${pin:+, pinned: $pin}; load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "settings: libx264 CRF $crf; medians of $runs runs"

declare -A T C
for p in $presets; do
  for i in $(seq "$runs"); do
    timed "floor,$p" ffmpeg -v error -y -i "$clip" -an -c:v libx264 -preset "$p" -crf "$crf" \
      "$work/floor_$p.mp4"
    timed "dvs,$p" "$build/tools/dvs_run" "$clip" -o "$work/dvs_$p.mp4" -y --quiet \
      --preset "$p" --crf "$crf" --profile 2>"$work/dvs_$p.log"
    timed "sensor,$p" "$build/tools/dvs_run" "$clip" -o "$work/dvs_sensor_$p.mp4" -y --quiet \
      --sensor-only --preset "$p" --crf "$crf" 2>"$work/dvs_sensor_$p.log"
    if [ -n "${BEFORE_DVS_RUN:-}" ]; then
      # shellcheck disable=SC2086
      timed "before,$p" "$BEFORE_DVS_RUN" "$clip" -o "$work/before_$p.mp4" -y --quiet \
        --preset "$p" --crf "$crf" ${BEFORE_ARGS:-} 2>"$work/before_$p.log"
    fi
    if [[ " ${VIDSTAB_PRESETS-veryfast} " == *" $p "* ]]; then
      timed "vidstab,$p" bash -c "ffmpeg -v error -y -i '$clip' \
        -vf vidstabdetect=result='$work/transforms.trf' -f null - && ffmpeg -v error -y \
        -i '$clip' -vf vidstabtransform=input='$work/transforms.trf' -c:v libx264 -preset $p \
        -crf $crf '$work/vidstab_$p.mp4'"
    fi
  done
done

fps_of() { local s; s=$(printf '%s\n' $1 | median); echo "$frames / $s" | bc -l; }
cpu_ms_of() { local s; s=$(printf '%s\n' $1 | median); echo "1000 * $s / $frames" | bc -l; }
printf '\n%-10s %8s %8s %6s %9s %8s %9s %8s %9s %9s %9s\n' preset floor dvs "/floor" \
  "sensor" "/floor" vidstab "dvs/vs" "floor MB" "dvs MB" "vidstab MB"
for p in $presets; do
  f=$(fps_of "${T[floor,$p]}")
  d=$(fps_of "${T[dvs,$p]}")
  s=$(fps_of "${T[sensor,$p]}")
  if [ -n "${T[vidstab,$p]:-}" ]; then
    v=$(fps_of "${T[vidstab,$p]}")
    vr=$(echo "$d / $v" | bc -l)
    vmb=$(size_mb "$work/vidstab_$p.mp4")
  else
    v=0 vr=0 vmb=0
  fi
  printf '%-10s %8.1f %8.1f %6.2f %9.1f %8.2f %9.1f %8.2f %9s %9s %9s\n' "$p" "$f" "$d" \
    "$(echo "$d / $f" | bc -l)" "$s" "$(echo "$s / $f" | bc -l)" "$v" "$vr" \
    "$(size_mb "$work/floor_$p.mp4")" "$(size_mb "$work/dvs_$p.mp4")" "$vmb"
  fc=$(cpu_ms_of "${C[floor,$p]}")
  dc=$(cpu_ms_of "${C[dvs,$p]}")
  sc=$(cpu_ms_of "${C[sensor,$p]}")
  printf '  CPU ms/frame: floor %.1f, dvs %.1f (floor / dvs %.2f), sensor-only %.1f (%.2f)' \
    "$fc" "$dc" "$(echo "$fc / $dc" | bc -l)" "$sc" "$(echo "$fc / $sc" | bc -l)"
  if [ -n "${C[vidstab,$p]:-}" ]; then
    vc=$(cpu_ms_of "${C[vidstab,$p]}")
    printf ', vidstab %.1f (vidstab / dvs %.2f)' "$vc" "$(echo "$vc / $dc" | bc -l)"
  fi
  printf '\n'
  grep -A1 "profile" "$work/dvs_$p.log" | tail -1 | sed "s/^/  dvs_run $p profile (ms\/frame):/"
  if [ -n "${T[before,$p]:-}" ]; then
    b=$(fps_of "${T[before,$p]}")
    bc_ms=$(cpu_ms_of "${C[before,$p]}")
    printf '  before (%s): %.1f fps, %.2f of the floor; now / before %.2f; CPU %.1f ms/frame\n' \
      "$BEFORE_DVS_RUN" "$b" "$(echo "$b / $f" | bc -l)" "$(echo "$d / $b" | bc -l)" "$bc_ms"
  fi
done
echo "(fps; /floor = dvs_run / plain decode + encode at the same preset; dvs/vs = dvs_run with"
echo " the flow model / vidstab's two passes; sizes of the last run's outputs; CPU = user + system"
echo " time of the whole command, medians)"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
