#!/usr/bin/env bash
# The main job: builds if needed, then runs both domains as separate processes on the synthetic scene
# (translate scenario) for ~15 s over loopback DDS and prints a short summary. Extra arguments go to
# mmt-controlled, e.g. ./scripts/demo.sh --scenario rotate
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh >/tmp/mmt-build.log 2>&1 || { tail -30 /tmp/mmt-build.log; echo "build failed (log: /tmp/mmt-build.log)"; exit 1; }
BIN=${BUILD_DIR:-build}/bin
OUT=${OUT_DIR:-$(mktemp -d /tmp/mmt-demo.XXXXXX)}
DURATION=${DURATION:-15}

echo "mmt demo: master and controlled domains for ${DURATION} s (logs and summaries in $OUT)"
"$BIN/mmt-master" --evaluate --duration $((DURATION + 2)) --summary-json "$OUT/master.json" >"$OUT/master.log" 2>&1 &
master=$!
sleep 1
controlled_rc=0
"$BIN/mmt-controlled" --duration "$DURATION" --scenario translate --summary-json "$OUT/controlled.json" "$@" \
  >"$OUT/controlled.log" 2>&1 || controlled_rc=$?
master_rc=0
wait $master || master_rc=$?

echo
grep -h '^controlled:' "$OUT/controlled.log" || tail -5 "$OUT/controlled.log"
grep -h '^master:' "$OUT/master.log" || tail -5 "$OUT/master.log"
if [ $controlled_rc -ne 0 ] || [ $master_rc -ne 0 ]; then
  echo "demo FAILED: exit codes controlled=$controlled_rc master=$master_rc"
  exit 1
fi
