#!/usr/bin/env bash
# The main job: builds if needed, then teleoperates over an emulated 8000 km link (40 ms ± 2 ms each way, the
# in-process network emulator on both sides): the simulated operator pushes the box 10 cm in the master's local
# model, the slave pushes the (simulated) real box through DDS, the tracker follows it, and both nodes print
# their summaries: how far the remote box moved, the model error after the push and the transparency figures.
# Environment: DURATION (s, default 20), NETEM (default "delay 40ms 2ms"), OUT_DIR. Extra arguments go to
# mmt-controlled, e.g. ./scripts/demo.sh --world-friction 0.8
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh >/tmp/mmt-build.log 2>&1 || { tail -30 /tmp/mmt-build.log; echo "build failed (log: /tmp/mmt-build.log)"; exit 1; }
BIN=${BUILD_DIR:-build}/bin
OUT=${OUT_DIR:-$(mktemp -d /tmp/mmt-demo.XXXXXX)}
DURATION=${DURATION:-20}
NETEM=${NETEM:-delay 40ms 2ms}

echo "mmt demo: teleoperation over an emulated link ($NETEM each way) for ${DURATION} s (logs and summaries in $OUT)"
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
