#!/usr/bin/env bash
# Reproduces the tracking results table (docs/tracking.md): every filter on every scenario, 2000 particles, seed 1.
# Prints a Markdown table; per-run JSON goes to ${OUT:-/tmp/mmt-tracking-table}.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BUILD_DIR:-build}/bin
OUT=${OUT:-/tmp/mmt-tracking-table}
mkdir -p "$OUT"
echo "| scenario | filter | trans RMS x/y/z mm | rot RMS r/p/y deg | mean mm / deg | success | static jitter mm / deg | delay frames | track ms mean / p99 |"
echo "|---|---|---|---|---|---|---|---|---|"
for s in ${SCENARIOS:-static translate rotate combined}; do
  for f in ${FILTERS:-basic kld wa kld-wa kalman pcl-kld}; do
    "$BIN/mmt-track-eval" --scenario "$s" --filter "$f" --particles "${PARTICLES:-2000}" --seed 1 \
      --json "$OUT/$s-$f.json" >/dev/null
    python3 - "$OUT/$s-$f.json" "$s" "$f" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); m = d['metrics']; t = d['timing_ms']['track']
r = lambda v: "/".join(f"{x:.2f}" for x in v)
print(f"| {sys.argv[2]} | {sys.argv[3]} | {r(m['trans_rms_mm'])} | {r(m['rot_rms_deg'])} | {m['trans_mean_mm']:.2f} / {m['rot_mean_deg']:.2f} | "
      f"{100*m['success_rate']:.0f} % | {m['static_jitter_mm']:.3f} / {m['static_jitter_deg']:.3f} | {m['filter_delay_frames']:.2f} | {t['mean']:.2f} / {t['p99']:.2f} |")
PY
  done
done
