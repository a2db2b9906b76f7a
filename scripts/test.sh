#!/usr/bin/env bash
# The whole test suite: builds if needed (installing the Debian packages when missing), then runs every
# test under ctest — unit tests in parallel, integration tests (real processes over DDS) one at a time — and ends
# with the tests that were skipped, each with its reason.
#   ./scripts/test.sh            everything (what .ci/run calls)
#   ./scripts/test.sh --unit     the fast lane: unit tests only (no processes, no host-timed windows)
# Further arguments go to ctest, e.g. ./scripts/test.sh -R Teleop
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
args=()
for a in "$@"; do
  case "$a" in
    --unit) args+=(-L unit) ;;
    *) args+=("$a") ;;
  esac
done
./scripts/build.sh
junit="$BUILD_DIR/ctest-junit.xml"
rm -f "$junit"
rc=0
ctest --test-dir "$BUILD_DIR" --output-on-failure -j 2 --output-junit "$(realpath "$BUILD_DIR")/ctest-junit.xml" \
  ${args[@]+"${args[@]}"} || rc=$?
[ -f "$junit" ] && python3 scripts/test-skips.py "$junit"
exit $rc
