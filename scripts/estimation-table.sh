#!/usr/bin/env bash
# The estimation experiment (docs/estimation.md): the remote world has μ 0.8 and twice the library's mass
# (0.5 and 0.30 kg for the default box); the simulated operator pushes the box 10 cm at a time along ±x
# (--sim-push-pattern alternate: the first push goes 5 cm, then the box shuttles; --workspace-scale 4 puts both
# faces in reach), 40 ms each way. One run
# without estimation, one with; prints per push |local − remote push distance| and the force error RMS.
# Environment: SECONDS_PER_RUN (default 75: eleven pushes), OUT_DIR.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh >/tmp/mmt-build.log 2>&1 || { tail -30 /tmp/mmt-build.log; echo "build failed"; exit 1; }
BIN=${BUILD_DIR:-build}/bin
OUT=${OUT_DIR:-$(mktemp -d /tmp/mmt-estimation.XXXXXX)}
RUN_S=${SECONDS_PER_RUN:-75}
netem=(--netem "delay 40ms 2ms")
domain=170
for mode in without with; do
  dir="$OUT/$mode"
  mkdir -p "$dir"
  extra=()
  if [ "$mode" = without ]; then extra=(--no-estimation); fi
  "$BIN/mmt-master" --duration $((RUN_S + 2)) --domain $domain --sim-script push --sim-push-pattern alternate --workspace-scale 4 \
    --evaluate "${netem[@]}" --stale-after 1.04 --summary-json "$dir/master.json" >"$dir/master.log" 2>&1 &
  master=$!
  sleep 1
  "$BIN/mmt-controlled" --duration "$RUN_S" --domain $domain --scenario teleop --world-friction 0.8 \
    --world-mass-scale 2 "${netem[@]}" "${extra[@]}" --summary-json "$dir/controlled.json" \
    >"$dir/controlled.log" 2>&1 || echo "controlled failed: $dir" >&2
  wait $master || echo "master failed: $dir" >&2
  domain=$((domain + 1))
done
python3 - "$OUT" <<'PY'
import json, os, sys
out = sys.argv[1]
def load(mode, n):
    try: return json.load(open(os.path.join(out, mode, n)))
    except Exception: return {}
runs = {m: (load(m, 'controlled.json'), load(m, 'master.json')) for m in ('without', 'with')}
pushes = {m: runs[m][1].get('pushes', []) for m in runs}
print("| push | distance (mm) | without: local − remote (mm) | with: local − remote (mm) | without: force error rms (N) | with: force error rms (N) |")
print("|---|---|---|---|---|---|")
nan = float('nan')
for i in range(max(len(p) for p in pushes.values())):
    row = []
    for m in ('without', 'with'):
        p = pushes[m][i] if i < len(pushes[m]) else {}
        row.append((p.get('remote_push_mm', nan), p.get('mismatch_mm', nan), p.get('force_error_rms_n', nan)))
    cut = any((pushes[m][i] if i < len(pushes[m]) else {}).get('cut_by_end') for m in pushes)
    print(f"| {i}{' (cut by the end)' if cut else ''} | {row[1][0]:.0f} | {row[0][1]:.1f} | {row[1][1]:.1f} | {row[0][2]:.2f} | {row[1][2]:.2f} |")
e = (runs['with'][0].get('estimation') or [{}])[0]
print()
print(f"learned: friction {e.get('friction', nan):.3f} (confidence {e.get('friction_confidence', nan):.2f}), "
      f"mass {e.get('mass_kg', nan):.3f} kg ({e.get('mass_confidence', nan):.2f}); μ·m {e.get('friction', nan) * e.get('mass_kg', nan):.3f} kg "
      f"(world 0.480); updates sent {e.get('updates_sent')}, suppressed {e.get('updates_suppressed')}, "
      f"applied {runs['with'][1].get('model_updates_applied')}; converged after {e.get('converged_after_s')} s")
for m in ('without', 'with'):
    t = runs[m][1].get('transparency', {}).get('force_error_n', {})
    print(f"{m}: force error rms over the run {t.get('rms', nan):.2f} N")
print(f"runs in {out}")
PY
