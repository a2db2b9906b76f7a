#!/usr/bin/env bash
# Reproduces the mesh results (docs/tracking.md): the can, the L bracket and the YCB cracker box (../shared/data)
# tracked by mmt-track-eval from detection on translate and combined (one thread, 2000 particles, seed 1); then each
# mesh against the box primitive of its bounding box in the same pose (mmt-bench-tracker --mesh-vs-box, a ratio
# within one run). Prints Markdown; per-run JSON goes to ${OUT:-/tmp/mmt-mesh-table}.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BUILD_DIR:-build}/bin
DATA=${DATA:-../shared/data}
OUT=${OUT:-/tmp/mmt-mesh-table}
mkdir -p "$OUT"
CAN=$DATA/meshes/can_330ml.obj BRACKET=$DATA/meshes/l_bracket.obj YCB=$DATA/ycb-box-meshes/003_cracker_box_textured.obj
for f in "$CAN" "$BRACKET" "$YCB"; do
  [ -f "$f" ] || { echo "mesh-table: $f is missing (set DATA to the folder with meshes/ and ycb-box-meshes/)" >&2; exit 2; }
done
echo "| object | scenario | mean error | success | symmetry | track ms (one thread) |"
echo "|---|---|---|---|---|---|"
for o in "can:$CAN" "bracket:$BRACKET" "ycb-cracker:$YCB"; do
  for s in translate combined; do
    "$BIN/mmt-track-eval" --scenario "$s" --object "mesh:${o#*:}" --particles 2000 --seed 1 --tracker-threads 1 \
      --json "$OUT/${o%%:*}-$s.json" >/dev/null
    python3 - "$OUT/${o%%:*}-$s.json" "${o%%:*}" "$s" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); m = d['metrics']
print(f"| {sys.argv[2]} | {sys.argv[3]} | {m['trans_mean_mm']:.2f} mm / {m['rot_mean_deg']:.2f}° | "
      f"{100*m['success_rate']:.0f} % | {d['config']['symmetry']} | {d['timing_ms']['track']['mean']:.2f} |")
PY
  done
done
echo
"$BIN/mmt-bench-tracker" --mesh-vs-box "can,bracket,mesh:$YCB" --frames 120 --json "$OUT/mesh-vs-box.json"
