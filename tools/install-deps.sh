#!/usr/bin/env bash
# Installs, from Debian 12 packages only, everything dvs needs. Idempotent: when every package
# is present it changes nothing and needs no network; otherwise it runs apt-get update, then
# installs what is missing. Needs root (it uses sudo when not run as root).
#
#   tools/install-deps.sh            build + run (libraries, compilers, OpenCV, FFmpeg's libs)
#   tools/install-deps.sh --test     + GoogleTest, Google Benchmark
#   tools/install-deps.sh --ci       + aarch64 cross compiler, qemu-user, clang, clang-format
set -euo pipefail

base=(build-essential g++ cmake ninja-build pkg-config git
      libeigen3-dev libxsimd-dev xtl-dev nlohmann-json3-dev libopencv-dev ffmpeg
      libavformat-dev libavcodec-dev libswscale-dev libavutil-dev)
testing=(libgtest-dev libgmock-dev libbenchmark-dev qemu-user-static)
ci=(g++-aarch64-linux-gnu clang clang-format libclang-rt-14-dev)

want=("${base[@]}")
for arg in "$@"; do
  case "$arg" in
    --test) want+=("${testing[@]}") ;;
    --ci) want+=("${testing[@]}" "${ci[@]}") ;;
    -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "install-deps.sh: unknown option '$arg' (try --help)" >&2; exit 2 ;;
  esac
done

missing=()
for pkg in "${want[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$pkg")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#want[@]} packages present"
  exit 0
fi

sudo=()
if [ "$(id -u)" -ne 0 ]; then
  sudo=(sudo)
fi
echo "install-deps: installing ${missing[*]}"
"${sudo[@]}" apt-get update -q
DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -q --no-install-recommends \
  "${missing[@]}"
