#!/usr/bin/env bash
# The main job: builds if needed, then teleoperates over an emulated 8000 km link (40 ms ± 2 ms each way, the
# in-process network emulator on both sides): the simulated operator pushes the box along +x in the master's local
# model, 10 cm a push, again and again while it is in reach; the slave pushes the (simulated) real box through
# DDS, the tracker follows it, and both nodes print their summaries: how far the remote box moved, the model
# error after the push and the transparency figures. The install and the build go to BUILD_LOG (named on
# screen), with their progress shown: about 10-15 minutes on a fresh 2-core machine, seconds once built.
# Environment: DURATION (s, default 20), NETEM (default "delay 40ms 2ms"), OUT_DIR, BUILD_LOG
# (default /tmp/mmt-build.log). Extra arguments go to mmt-controlled, e.g. ./scripts/demo.sh --world-friction 0.8
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_LOG=${BUILD_LOG:-/tmp/mmt-build.log}

# The build's progress from its log lines: ninja's [N/M] steps (on one line on a terminal, every 10 % otherwise)
# and the packages apt sets up.
progress() {
  awk -v tty="$([ -t 1 ] && echo 1 || echo 0)" '
    /^install-deps: installing/ { print "  installing the missing Debian packages (apt; the longest part of a first run)"; fflush(); next }
    /^Setting up / { if (tty) { printf "\r  set up %-60s", $3; fflush() } next }
    /^\[[0-9]+\/[0-9]+\]/ {
      split(substr($1, 2, length($1) - 2), a, "/"); pct = int(100 * a[1] / a[2])
      if (tty) { printf "\r  compiling: %d of %d steps (%d %%)%-30s", a[1], a[2], pct, ""; fflush() }
      else if (pct >= shown + 10 || a[1] == a[2]) { printf "  compiling: %d of %d steps (%d %%)\n", a[1], a[2], pct; shown = pct; fflush() }
    }
    END { if (tty) printf "\n" }'
}

echo "mmt demo: installing what is missing and building (a first run takes 10-15 min on 2 cores; later runs seconds)"
echo "  full log: $BUILD_LOG"
if ! ./scripts/build.sh 2>&1 | tee "$BUILD_LOG" | progress; then
  tail -30 "$BUILD_LOG"
  echo "build failed (full log: $BUILD_LOG)"
  exit 1
fi
BIN=${BUILD_DIR:-build}/bin
OUT=${OUT_DIR:-$(mktemp -d /tmp/mmt-demo.XXXXXX)}
DURATION=${DURATION:-20}
NETEM=${NETEM:-delay 40ms 2ms}

echo "mmt demo: teleoperation over an emulated link ($NETEM each way) for ${DURATION} s, then both summaries"
echo "  logs and summaries in $OUT"
"$BIN/mmt-master" --duration $((DURATION + 2)) --sim-script push --netem "$NETEM" --evaluate \
  --summary-json "$OUT/master.json" >"$OUT/master.log" 2>&1 &
master=$!
sleep 1
controlled_rc=0
"$BIN/mmt-controlled" --duration "$DURATION" --scenario teleop --netem "$NETEM" --summary-json "$OUT/controlled.json" \
  "$@" >"$OUT/controlled.log" 2>&1 || controlled_rc=$?
master_rc=0
wait $master || master_rc=$?

echo
grep -h '^controlled' "$OUT/controlled.log" || tail -5 "$OUT/controlled.log"
grep -h '^master' "$OUT/master.log" || tail -5 "$OUT/master.log"
if [ $controlled_rc -ne 0 ] || [ $master_rc -ne 0 ]; then
  echo "demo FAILED: exit codes controlled=$controlled_rc master=$master_rc"
  exit 1
fi
