#!/usr/bin/env bash
# The fault table (docs/security.md, "Faults mid-push"): each fault injected mid-push by the PushFaults integration
# tests (the master killed, the controlled node killed, a 2 s link outage, CPU starvation), run here and printed as
# Markdown with their figures. Environment: BUILD_DIR (default build). Exit status: that of the tests.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh >/tmp/mmt-build.log 2>&1 || { tail -30 /tmp/mmt-build.log; echo "build failed"; exit 1; }
rows=$(mktemp /tmp/mmt-faults.XXXXXX.jsonl)
rc=0
MMT_FAULT_ROWS="$rows" "${BUILD_DIR:-build}/tests/integration_tests" --gtest_filter='PushFaults.*' >"$rows.log" 2>&1 || rc=$?
python3 - "$rows" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
print("| fault | held | figures |")
print("|---|---|---|")
for r in rows:
    fault, ok = r.pop("fault"), r.pop("passed")
    figs = ", ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}" for k, v in r.items())
    print(f"| {fault} | {'yes' if ok else 'NO'} | {figs} |")
if len(rows) < 4: print(f"\n{4 - len(rows)} fault(s) stopped before their figures: see the test log")
PY
echo "test log: $rows.log"
exit $rc
