#!/usr/bin/env bash
# The whole test suite: builds if needed (installing the Debian packages when missing), then runs every
# test under ctest — unit tests in parallel, integration tests (real processes over DDS) one at a time.
# Extra arguments go to ctest, e.g. ./scripts/test.sh -L unit
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure -j 2 "$@"
