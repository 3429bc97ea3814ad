#!/usr/bin/env bash
# Installs every Debian 12 package Plume's build, tests and tools need. Idempotent: does nothing
# when all are installed. Uses sudo when not run as root.
# --sanitize: also the sanitizer build's (scripts/test-sanitized.sh): clang, its runtimes
# (AddressSanitizer, UBSan, libFuzzer) and llvm-symbolizer for readable reports.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build pkg-config git
  # core libraries
  libopenvdb-dev libtbb-dev libblosc-dev zlib1g-dev libimath-dev libopenexr-dev libboost-iostreams-dev
  libopenimageio-dev libeigen3-dev libglm-dev nlohmann-json3-dev libfmt-dev libhdf5-dev libfftw3-dev
  libcli11-dev doctest-dev
  # GL: headless OSMesa for the CLI and tests, GLFW + ImGui for the app, glad to generate the loader
  libosmesa6-dev libglfw3-dev libimgui-dev libstb-dev python3 python3-glad
  # tests compare against Debian's own OpenVDB Python bindings
  python3-openvdb python3-numpy
  # looking at the app without a display; video export
  xvfb xauth imagemagick ffmpeg
)
if [[ ${1:-} == --sanitize ]]; then
  PACKAGES+=(clang libclang-rt-14-dev llvm)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
