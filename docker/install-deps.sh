#!/usr/bin/env bash
# Installs exactly the Debian 12 packages mmt needs to build and test, skipping those already present.
# Used by the README's commands and by docker/Dockerfile. Needs root (or sudo) only when something is missing.
set -euo pipefail

PACKAGES=(
  # toolchain
  cmake g++ ninja-build pkg-config ccache
  # DDS: Fast DDS + Fast CDR, the IDL compiler and the `fastdds` CLI (shm clean)
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  # math, point clouds, physics, meshes (OBJ/PLY objects)
  libeigen3-dev libpcl-dev libbullet-dev libassimp-dev
  # recordings: 16-bit depth PNG
  libpng-dev
  # sensors and devices
  libopenni2-dev libfreenect-dev libhidapi-dev libusb-1.0-0-dev
  # configuration and summaries
  libyaml-cpp-dev nlohmann-json3-dev
  # plots of mmt-track-eval
  gnuplot-nox
  # views and their screenshots
  libpng-dev xvfb
  # tests
  libgtest-dev python3
)

missing=()
for p in "${PACKAGES[@]}"; do
  # dpkg-query prints "install ok installed" only for fully installed packages
  if [ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null)" != "install ok installed" ]; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages are present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: run as root or install sudo" >&2; exit 1; }
  SUDO="sudo"
fi
$SUDO apt-get update
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
