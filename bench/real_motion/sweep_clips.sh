# Sourced by the path-sweep scripts: the split they all score. sweep_clips WORK_DIR sets
#   val_real, val_parallax, val_synthetic   the validation clips by kind (names)
#   clips                                   dvs_path_sweep's --clip arguments: the real train
#                                           clips (EIS and Gaussian tuning), then every val clip
# WORK_DIR is render_clips.sh's folder.
sweep_clips() {
  local work=$1 d name n
  val_real=(steady_09 steady_19 steady_27 android_twist)
  val_parallax=(parallax_101 parallax_102)
  val_synthetic=(walking_101 walking_102)
  clips=()
  for d in "$work"/train/*/; do
    name=$(basename "$d")
    case $name in
      steady_*|coremotion_*|phone_*) clips+=(--clip "train:real:$d$name") ;;
    esac
  done
  for n in "${val_real[@]}"; do clips+=(--clip "val:real:$work/val/$n/$n"); done
  for n in "${val_parallax[@]}"; do clips+=(--clip "val:parallax:$work/val/$n/$n"); done
  for n in "${val_synthetic[@]}"; do clips+=(--clip "val:synthetic:$work/val/$n/$n"); done
}
