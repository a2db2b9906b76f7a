#!/usr/bin/env bash
# The teleoperation experiment (docs/teleoperation.md): one-way delays of 0, 20, 40, 100, 250 and 500 ms on both
# sides (the in-process emulator, 5 % jitter), with the remote world matching the model and with a friction
# mismatch (world μ 0.8 against the model's 0.5), and a push aimed 3 cm beside the face's middle (the box yaws).
# Each row is one 20 s run of the push script; prints a Markdown table. Environment: SECONDS_PER_RUN (default 20),
# DELAYS (default "0 20 40 100 250 500"), CASES (default "0.5:0 0.8:0 0.5:0.03", world μ:push offset in m),
# OBJECT (the library object, default the library's box), LOSS (packet loss each way, %, default 0),
# DOMAIN (the first DDS domain, default 200), OUT_DIR.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh >/tmp/mmt-build.log 2>&1 || { tail -30 /tmp/mmt-build.log; echo "build failed"; exit 1; }
BIN=${BUILD_DIR:-build}/bin
OUT=${OUT_DIR:-$(mktemp -d /tmp/mmt-teleop.XXXXXX)}
RUN_S=${SECONDS_PER_RUN:-20}
DELAYS=${DELAYS:-0 20 40 100 250 500}
CASES=${CASES:-0.5:0 0.8:0 0.5:0.03}
domain=${DOMAIN:-200}
echo "| one-way delay | world μ | push offset (mm) | remote push (mm) | local push (mm) | remote yaw (°) | model error in contact max (°) | model error after (mm / °) | force error rms / p99 (N) | onset / steady / release rms (N) | largest correction step (N) | correction energy (J) | slave holds |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for delay in $DELAYS; do
  for case in $CASES; do
    mu=${case%%:*} offset=${case##*:}
    dir="$OUT/d${delay}-mu${mu}-off${offset}"
    mkdir -p "$dir"
    netem=()
    loss=${LOSS:-0}
    spec=""
    if [ "$delay" -gt 0 ]; then spec="delay ${delay}ms $((delay / 20 + 1))ms"; fi
    if [ "$loss" != 0 ]; then spec="$spec loss ${loss}%"; fi
    if [ -n "$spec" ]; then netem=(--netem "${spec# }"); fi
    object=()
    if [ -n "${OBJECT:-}" ]; then object=(--object "$OBJECT"); fi
    # Poses arrive `delay` after capture: a body is stale only after that plus a second without news.
    stale=$(python3 -c "print(1.0 + $delay / 1000.0)")
    "$BIN/mmt-master" --duration $((RUN_S + 2)) --domain $domain --sim-script push --sim-push-offset "$offset" --evaluate "${netem[@]}" \
      --stale-after "$stale" --summary-json "$dir/master.json" >"$dir/master.log" 2>&1 &
    master=$!
    sleep 1
    "$BIN/mmt-controlled" --duration "$RUN_S" --domain $domain --scenario teleop "${object[@]}" --world-friction "$mu" "${netem[@]}" \
      --summary-json "$dir/controlled.json" >"$dir/controlled.log" 2>&1 || echo "controlled failed: $dir" >&2
    wait $master || echo "master failed: $dir" >&2
    python3 - "$dir" "$delay" "$mu" "$offset" <<'PY'
import json, sys, os
d, delay, mu, offset = sys.argv[1:]
def load(n):
    p = os.path.join(d, n)
    try: return json.load(open(p))
    except Exception: return {}
c, m = load('controlled.json'), load('master.json')
try: remote = c['world']['objects'][0]['displacement_m'] * 1e3
except Exception: remote = float('nan')
try: local = m['model_objects'][0]['model_displacement_m'] * 1e3
except Exception: local = float('nan')
try: yaw = c['world']['objects'][0]['yaw_deg']
except Exception: yaw = float('nan')
yaw_err = m.get('model_error_in_contact_deg', {}).get('max', float('nan'))
t = m.get('transparency', {})
fe = t.get('force_error_n', {})
me, md = m.get('model_error_final_mm', float('nan')), m.get('model_error_final_deg', float('nan'))
ph = t.get('force_error_phases', {})
phases = " / ".join(f"{ph.get(k, {}).get('rms_n', float('nan')):.2f}" for k in ('onset', 'steady', 'release'))
print(f"| {delay} ms | {mu} | {float(offset) * 1e3:.0f} | {remote:.0f} | {local:.0f} | {yaw:.1f} | {yaw_err:.2f} | {me:.2f} / {md:.2f} | {fe.get('rms', float('nan')):.2f} / "
      f"{fe.get('p99', float('nan')):.2f} | {phases} | {t.get('correction_step_max_n', float('nan')):.3f} | "
      f"{t.get('correction_energy_j', float('nan')):.2f} | {c.get('slave', {}).get('holds', '?')} |")
PY
    domain=$((domain + 1))
  done
done
echo
echo "runs in $OUT"
