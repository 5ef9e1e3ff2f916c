#!/usr/bin/env bash
# The path half of real_motion_eval.sh twice: on the clips as rendered (exact gyro) and with
# every clip's gyro corrupted (dvs_path_sweep --gyro-corrupt, the same corruption dvs_train
# --gyro-corrupt trains with: white noise, a drifting bias, a clock offset). With the corrupted
# gyro every method sees the measured motion and is scored as the camera the viewer sees,
# V ⊗ M* ⊗ T, against the true motion, so the optical flow (computed from the true images) can
# carry information the gyro lacks. The EIS and the online Gaussian are tuned on the train split
# under the same condition. Each learned model runs full, with its flow input zeroed and
# sensor-only (zero flow code).
#
# usage: bench/real_motion/corrupted_gyro_sweep.sh [BUILD_DIR] [WORK_DIR] [OUT_DIR]
# env:   WEIGHTS="label=FILE ..." (default: default=weights/dvs_default.dvsw)
#        CORRUPT (offset=20,noise=0.3,bias=0.5,walk=0.1,seed=1)
#        RUNS ("clean corrupted"): which of the two sweeps to run
#        SWEEP_ARGS: more dvs_path_sweep options, e.g. for a 1 s model
#          "--eis-lookaheads 0,0.2,0.4,0.6,0.8,1 --gauss-lookaheads 0.4,1"
# WORK_DIR is render_clips.sh's folder (rendered first if missing).
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$here/build}" && pwd)
work=${2:-/tmp/dvs-real-motion}
out=${3:-$work/eval-corrupted}
weights=${WEIGHTS:-default=$here/weights/dvs_default.dvsw}
corrupt=${CORRUPT:-offset=20,noise=0.3,bias=0.5,walk=0.1,seed=1}
sweep=$build/bench/real_motion/dvs_path_sweep
[[ -x $sweep ]] || { echo "corrupted_gyro_sweep.sh: $sweep not built" >&2; exit 2; }
bash "$here/bench/real_motion/render_clips.sh" "$build" "$work"
# shellcheck source=sweep_clips.sh
source "$here/bench/real_motion/sweep_clips.sh"
sweep_clips "$work"
methods=(--method none --method eis:0.4:0.4 --method gaussian:0.5)
for lw in $weights; do
  label=${lw%%=*} file=${lw#*=}
  methods+=(--method "learned:$label:$file:full" --method "learned:$label-zeroflow:$file:zeroflow"
            --method "learned:$label-sensor:$file:sensor")
done
mkdir -p "$out"
for run in ${RUNS:-clean corrupted}; do
  extra=()
  [[ $run == corrupted ]] && extra=(--gyro-corrupt "$corrupt")
  # shellcheck disable=SC2086
  "$sweep" "${clips[@]}" "${methods[@]}" "${extra[@]}" ${SWEEP_ARGS:-} \
    --flow-cache "$work/flow-cache" -o "$out/$run"
done
echo "corrupted_gyro_sweep.sh: wrote $out/{${RUNS:-clean corrupted}}/summary.md"
