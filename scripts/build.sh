#!/usr/bin/env bash
# Installs the Debian packages if missing, then configures and builds mmt (Release) into build/.
# Environment: BUILD_DIR (default build), BUILD_TYPE (default Release), JOBS (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
./docker/install-deps.sh
if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}"
fi
cmake --build "$BUILD_DIR" -j "${JOBS:-2}"
