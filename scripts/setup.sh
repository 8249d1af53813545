#!/usr/bin/env bash
# Installs every Debian package Wayfinder needs (skipping those already present), then configures and
# builds. Run as root on Debian 12. Idempotent: a second run installs nothing and rebuilds incrementally.
#
#   scripts/setup.sh            install + configure + build (Release, build/)
#   scripts/setup.sh --deps     install packages only
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${WAYFINDER_BUILD_DIR:-$here/build}

packages=(
  # toolchain
  build-essential cmake pkg-config git ca-certificates
  # simulation and rendering
  libmujoco-dev libqhull-dev libegl-dev libegl-mesa0 libgl-dev libgl1-mesa-dri libgles-dev libglm-dev
  # vision, geometry, assets, fonts
  libopencv-dev libopencv-contrib-dev libeigen3-dev libpcl-dev libassimp-dev libfreetype-dev fonts-dejavu-core fonts-dejavu-extra fonts-liberation2
  # OCR and voice
  libtesseract-dev tesseract-ocr-eng libespeak-ng-dev espeak-ng-data
  # sensors on the rig
  libfreenect-dev libfreenect-bin libopenni2-dev libgpiod-dev
  # config and data files
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  # belt protocol: CRC-32 and HMAC-SHA256
  zlib1g-dev nettle-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # the report check: headless Chromium renders report.html
  chromium
  # the belt protocol fuzz target (libFuzzer)
  clang libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if ((${#missing[@]})); then
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup.sh: missing packages (${missing[*]}); run as root to install them" >&2
    exit 1
  fi
  echo "setup.sh: installing ${#missing[@]} packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update
  apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "setup.sh: all ${#packages[@]} Debian packages present"
fi

[ "${1:-}" = "--deps" ] && exit 0

jobs=${WAYFINDER_JOBS:-$(nproc)}
cmake -S "$here" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build_dir" -j "$jobs"
