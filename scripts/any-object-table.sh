#!/usr/bin/env bash
# The any-object experiment (docs/teleoperation.md, "Any object in a cluttered scene"): at 40 ms each way (5 %
# jitter), one 20 s run of the push script per scene, one row per object of each run: the remote world's displacement
# and yaw of each object against the local model's, the model's error against the truth 0.5 s after the object
# rested, and the force error while the operator or the slave touched it. Scenes: two boxes (the first pushed into
# the second), a can (mesh file of ../shared/data, skipped when absent), and teleop-clutter pushed at each of its
# box, can and bracket.
# Environment: SECONDS_PER_RUN (default 20), OUT_DIR, DELAY_MS (default 40).
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BUILD_DIR:-build}/bin
OUT=${OUT_DIR:-$(mktemp -d /tmp/mmt-any-object.XXXXXX)}
RUN_S=${SECONDS_PER_RUN:-20}
DELAY=${DELAY_MS:-40}
MESHES=$(cd "$(dirname "$0")/../.." && pwd)/shared/data/meshes
domain=195
netem=(--netem "delay ${DELAY}ms $((DELAY / 20 + 1))ms")
stale=$(python3 -c "print(1.0 + $DELAY / 1000.0)")
scenes=("two-boxes|--scenario teleop --object box:0.21x0.09x0.06,box:0.12x0.08x0.05|")
[ -f "$MESHES/can_330ml.obj" ] && scenes+=("can|--scenario teleop --object mesh:$MESHES/can_330ml.obj|")
scenes+=("clutter|--scenario teleop-clutter|" "clutter->can|--scenario teleop-clutter|--sim-target can"
         "clutter->bracket|--scenario teleop-clutter|--sim-target bracket"
         "off-centre|--scenario teleop|--sim-push-offset 0.03")
[ -f "$MESHES/can_330ml.obj" ] && scenes+=("five|--scenario teleop --object box:0.21x0.09x0.06,box:0.12x0.08x0.05,mesh:$MESHES/can_330ml.obj,mesh:$MESHES/l_bracket.obj,box:0.10x0.07x0.04|")
echo "| scene | object | remote push (mm) | local push (mm) | remote yaw (°) | model error after (mm / °) | force error rms while touched (N) | scene: force error rms (N), haptic tick p99 (µs) |"
echo "|---|---|---|---|---|---|---|---|"
for scene in "${scenes[@]}"; do
  IFS='|' read -r name cargs margs <<<"$scene"
  dir="$OUT/${name//[^a-z0-9-]/_}"
  mkdir -p "$dir"
  # shellcheck disable=SC2086  # the scene's arguments are words
  "$BIN/mmt-master" --duration $((RUN_S + 2)) --domain $domain --sim-script push --evaluate "${netem[@]}" \
    --stale-after "$stale" $margs --summary-json "$dir/master.json" >"$dir/master.log" 2>&1 &
  master=$!
  sleep 1
  # shellcheck disable=SC2086
  "$BIN/mmt-controlled" --duration "$RUN_S" --domain $domain $cargs "${netem[@]}" \
    --summary-json "$dir/controlled.json" >"$dir/controlled.log" 2>&1 || echo "controlled failed: $dir" >&2
  wait $master || echo "master failed: $dir" >&2
  python3 - "$dir" "$name" <<'PY'
import json, sys, os
d, scene = sys.argv[1:]
def load(n):
    try: return json.load(open(os.path.join(d, n)))
    except Exception: return {}
c, m = load('controlled.json'), load('master.json')
names = [o.get('name', str(o.get('id'))) for o in c.get('objects', [])]
nan = float('nan')
fe_all = m.get('transparency', {}).get('force_error_n', {}).get('rms', nan)
tick = m.get('haptic', {}).get('compute_us', {}).get('p99', nan)
for i, w in enumerate(c.get('world', {}).get('objects', [])):
    mo = m.get('model_objects', [])
    o = mo[i] if i < len(mo) else {}
    fe = o.get('force_error_rms_n')
    print(f"| {scene} | {names[i] if i < len(names) else i} | {w['displacement_m'] * 1e3:.1f} | "
          f"{o.get('model_displacement_m', nan) * 1e3:.1f} | {w.get('yaw_deg', nan):.1f} | "
          f"{o.get('model_error_final_mm', nan):.2f} / {o.get('model_error_final_deg', nan):.2f} | "
          f"{'—' if fe is None else f'{fe:.2f}'} | {f'{fe_all:.2f}, {tick:.0f}' if i == 0 else ''} |")
PY
  domain=$((domain + 1))
done
echo
echo "runs in $OUT"
