#!/usr/bin/env bash
# ctest's batch_recipe: docs/batch.md's lines on two tiny dvs_synth clips in a fresh temporary
# folder, through GNU parallel (when installed), make -j2 and an array-job index, checking every
# output and that reruns skip finished clips and redo a missing one.
#   batch_test.sh SOURCE_DIR TOOLS_DIR
set -euo pipefail
src=$1 tools=$2
work=$(mktemp -d --tmpdir dvs_batch_test.XXXXXX)
trap 'rm -rf "$work"' EXIT
export DVS_RUN=$tools/dvs_run
fail() { echo "batch test: $*" >&2; exit 1; }

for seed in 1 2; do
  "$tools/dvs_synth" -y --out "$work/clips" --name "clip$seed" --seed "$seed" --profile walking \
    --width 128 --height 72 --fps 30 --duration 0.6 >/dev/null 2>&1 || fail "dvs_synth failed"
done
find "$work/clips" -name '*.mp4' | sort >"$work/clips.txt"
[ "$(wc -l <"$work/clips.txt")" -eq 2 ] || fail "expected 2 clips, got $(cat "$work/clips.txt")"

check_out() {  # OUT_DIR [SEEDS]: those clips stabilized, with a path of one row per frame
  for seed in ${2:-1 2}; do
    [ -s "$1/clip${seed}_stabilized.mp4" ] || fail "$1: no clip${seed}_stabilized.mp4"
    rows=$(($(wc -l <"$1/clip${seed}_path.csv") - 1))
    [ "$rows" -eq 18 ] || fail "$1/clip${seed}_path.csv: $rows rows, expected 18"
  done
}

# GNU parallel, as docs/batch.md writes it.
if command -v parallel >/dev/null 2>&1; then
  parallel -j2 --halt now,fail=1 "$src/tools/batch/stabilize_one.sh" {} "$work/out_parallel" \
    <"$work/clips.txt" >/dev/null
  check_out "$work/out_parallel"
  again=$(parallel -j2 "$src/tools/batch/stabilize_one.sh" {} "$work/out_parallel" <"$work/clips.txt")
  [ "$(grep -c skipped <<<"$again")" -eq 2 ] || fail "a rerun did not skip finished clips: $again"
else
  echo "batch test: GNU parallel not installed; its recipe not run"
fi

# make -j2: a rerun with one output deleted redoes that clip only.
make -s -f "$src/tools/batch/Makefile" -j2 CLIPS="$work/clips" OUT="$work/out_make" >/dev/null
check_out "$work/out_make"
rm "$work/out_make/clip2_stabilized.mp4"
redo=$(make -f "$src/tools/batch/Makefile" -j2 CLIPS="$work/clips" OUT="$work/out_make")
grep -q "clip2.mp4 ->" <<<"$redo" || fail "make did not redo the deleted clip: $redo"
! grep -q "clip1.mp4 ->" <<<"$redo" || fail "make redid a finished clip: $redo"
check_out "$work/out_make"

# An array job's line: task i takes line i of the list.
"$src/tools/batch/stabilize_one.sh" --from-list "$work/clips.txt" 2 "$work/out_array" >/dev/null
check_out "$work/out_array" 2
[ ! -e "$work/out_array/clip1_stabilized.mp4" ] || fail "task 2 stabilized line 1 too"
if "$src/tools/batch/stabilize_one.sh" --from-list "$work/clips.txt" 3 "$work/out_array" 2>/dev/null; then
  fail "index 3 of a 2-line list was accepted"
fi
echo "batch test: parallel, make -j2 and an array index stabilized their clips; reruns skip"
