#!/usr/bin/env bash
# Stabilizes one clip with dvs_run: the unit of work that GNU parallel, make -j or a cluster's
# array job runs many of at once (docs/batch.md). It never schedules anything itself.
#
#   stabilize_one.sh CLIP OUT_DIR [dvs_run options...]
#   stabilize_one.sh --from-list LIST INDEX OUT_DIR [dvs_run options...]
#
# CLIP is anything dvs_run takes (a video with its sensor log beside it, a recording folder).
# --from-list takes line INDEX (1-based) of LIST, for array jobs ($SLURM_ARRAY_TASK_ID,
# $PBS_ARRAY_INDEX, $SGE_TASK_ID, $LSB_JOBINDEX).
# Writes OUT_DIR/STEM_stabilized.mp4, OUT_DIR/STEM_path.csv and OUT_DIR/STEM.log (dvs_run's
# messages). A clip whose video is already there is skipped, so a rerun after a failure or a
# cancelled job does only what is missing; dvs_run writes under a temporary name and renames at
# the end, so a killed run leaves no half-written video behind.
# Environment: DVS_RUN (the dvs_run to use; default: dvs_run on PATH, else the build tree's).
# Exit status: dvs_run's (0 also for a skipped clip); 2 on usage errors.
set -euo pipefail

usage() {
  sed -n '5,6p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

if [ "${1:-}" = "--from-list" ]; then
  [ $# -ge 4 ] || usage
  list=$2 index=$3
  shift 3
  [[ "$index" =~ ^[1-9][0-9]*$ ]] || { echo "stabilize_one.sh: INDEX must be a line number >= 1, got '$index'" >&2; exit 2; }
  [ -r "$list" ] || { echo "stabilize_one.sh: cannot read list '$list'" >&2; exit 2; }
  clip=$(sed -n "${index}p" "$list")
  [ -n "$clip" ] || { echo "stabilize_one.sh: $list has no line $index" >&2; exit 2; }
else
  [ $# -ge 2 ] || usage
  clip=$1
  shift
fi
out_dir=$1
shift

if [ -n "${DVS_RUN:-}" ]; then
  dvs_run=$DVS_RUN
elif command -v dvs_run >/dev/null 2>&1; then
  dvs_run=$(command -v dvs_run)
else
  dvs_run="$(cd "$(dirname "$0")/../.." && pwd)/build/tools/dvs_run"
fi
[ -x "$dvs_run" ] || { echo "stabilize_one.sh: no dvs_run at '$dvs_run' (set DVS_RUN)" >&2; exit 2; }
[ -e "$clip" ] || { echo "stabilize_one.sh: no such clip '$clip'" >&2; exit 2; }

stem=$(basename "$clip")
stem=${stem%.*}
mkdir -p "$out_dir"
video="$out_dir/${stem}_stabilized.mp4"
if [ -e "$video" ]; then
  echo "stabilize_one.sh: $clip: $video exists, skipped"
  exit 0
fi
status=0
# -y: the video is the mark of a finished clip; side outputs of an unfinished one are replaced.
"$dvs_run" "$clip" -o "$video" --path-csv "$out_dir/${stem}_path.csv" --quiet -y "$@" \
  >"$out_dir/$stem.log" 2>&1 || status=$?
if [ $status -eq 0 ]; then
  echo "stabilize_one.sh: $clip -> $video"
else
  echo "stabilize_one.sh: $clip FAILED (exit $status), see $out_dir/$stem.log" >&2
fi
exit $status
