#!/usr/bin/env bash
# The transparency benchmark (docs/teleoperation.md): does the hand feel what the robot meets, for every object
# and every delay MMT is for. One push-script run per row; a Markdown table with, per row: the force error RMS
# (felt against met, paired by command), the same in just-noticeable differences (summary
# transparency.force_error_jnd: RMS over 10 % of the mean felt force), the onset / steady / release split, the
# largest felt force step and correction step, how far the push went, the model's error after, and the worst
# mismatch of a completed push (the run's end cut none of it). In a mismatched world (μ 0.8, mass × 2: the model
# learns it) the force error is also given from the fourth push on.
# Environment:
#   OBJECTS  default "box-21x9x6 ycb-cracker-box ycb-sugar-box ycb-gelatin-box can bracket box-into-box"
#            (can and bracket: the built-in meshes, written by mmt-track-eval --export-mesh; the bracket is pushed
#            at its inner corner in the teleop-clutter scene; box-into-box: the first of two boxes pushed into the
#            second)
#   DELAYS   default "0 40 100 250 500 1000" (ms each way, 5 % jitter)
#   WORLDS   default "matched mismatched"
#   SECONDS_PER_RUN (default 20; 30 from 500 ms on), DOMAIN (first DDS domain, default 200), OUT_DIR
# The full matrix is 84 runs (about 35 minutes); pick rows with the variables above.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh >/tmp/mmt-build.log 2>&1 || { tail -30 /tmp/mmt-build.log; echo "build failed"; exit 1; }
BIN=${BUILD_DIR:-build}/bin
OUT=${OUT_DIR:-$(mktemp -d /tmp/mmt-transparency.XXXXXX)}
OBJECTS=${OBJECTS:-box-21x9x6 ycb-cracker-box ycb-sugar-box ycb-gelatin-box can bracket box-into-box}
DELAYS=${DELAYS:-0 40 100 250 500 1000}
WORLDS=${WORLDS:-matched mismatched}
domain=${DOMAIN:-200}
mkdir -p "$OUT"
"$BIN/mmt-track-eval" --export-mesh "can:$OUT/can.obj" >/dev/null 2>&1
"$BIN/mmt-track-eval" --export-mesh "bracket:$OUT/bracket.obj" >/dev/null 2>&1

scene_args() {  # OBJECT -> "controlled arguments|master arguments"
  case "$1" in
    can) echo "--scenario teleop --object mesh:$OUT/can.obj|" ;;
    bracket) echo "--scenario teleop-clutter|--sim-target bracket" ;;
    box-into-box) echo "--scenario teleop --object box:0.21x0.09x0.06,box:0.12x0.08x0.05|" ;;
    *) echo "--scenario teleop --object $1|" ;;
  esac
}

echo "| object | world | one-way delay (ms) | force error rms (N) | in JND | onset / steady / release rms (N) | after learning rms (N) | largest felt step (N) | largest correction step (N) | pushed (mm) | model after (mm / °) | worst completed push mismatch (mm) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for object in $OBJECTS; do
  IFS='|' read -r cargs margs <<<"$(scene_args "$object")"
  for world in $WORLDS; do
    wargs=()
    [ "$world" = mismatched ] && wargs=(--world-friction 0.8 --world-mass-scale 2)
    for delay in $DELAYS; do
      dir="$OUT/$object-$world-$delay"
      mkdir -p "$dir"
      netem=()
      [ "$delay" -gt 0 ] && netem=(--netem "delay ${delay}ms $((delay / 20 + 1))ms")
      secs=${SECONDS_PER_RUN:-20}
      [ "$delay" -ge 500 ] && secs=$((secs + 10))
      stale=$(python3 -c "print(1.0 + $delay / 1000.0)")
      # shellcheck disable=SC2086  # the scene's arguments are words
      "$BIN/mmt-master" --duration $((secs + 3)) --domain "$domain" --sim-script push --evaluate ${netem[@]+"${netem[@]}"} \
        --stale-after "$stale" $margs --summary-json "$dir/master.json" >"$dir/master.log" 2>&1 &
      master=$!
      until grep -q "running on domain" "$dir/master.log" 2>/dev/null; do kill -0 $master 2>/dev/null || break; sleep 0.1; done
      # shellcheck disable=SC2086
      "$BIN/mmt-controlled" --duration "$secs" --domain "$domain" $cargs ${wargs[@]+"${wargs[@]}"} ${netem[@]+"${netem[@]}"} \
        --summary-json "$dir/controlled.json" >"$dir/controlled.log" 2>&1 || echo "controlled failed: $dir" >&2
      wait $master || echo "master failed: $dir" >&2
      domain=$((domain + 1))
      python3 - "$dir" "$object" "$world" "$delay" <<'PY'
import json, math, os, sys
d, obj, world, delay = sys.argv[1:]
def load(n):
    try: return json.load(open(os.path.join(d, n)))
    except Exception: return {}
c, m = load('controlled.json'), load('master.json')
nan = float('nan')
t = m.get('transparency', {})
fe = t.get('force_error_n', {}).get('rms', nan)
ph = t.get('force_error_phases', {})
phases = " / ".join(f"{ph.get(k, {}).get('rms_n', nan):.2f}" for k in ('onset', 'steady', 'release'))
pushes = m.get('pushes', [])
whole = [p for p in pushes if not p.get('cut_by_end')]
late = [p for p in whole[3:] if p.get('pairs', 0) > 0]
after = math.sqrt(sum(p['force_error_rms_n'] ** 2 * p['pairs'] for p in late) / sum(p['pairs'] for p in late)) if late else nan
mism = max((p['mismatch_mm'] for p in whole if 'mismatch_mm' in p), default=nan)
try: pushed = c['world']['objects'][0]['displacement_m'] * 1e3
except Exception: pushed = nan
me, md = m.get('model_error_final_mm', nan), m.get('model_error_final_deg', nan)
late_rms = f"{after:.3f}" if world == 'mismatched' else '–'
print(f"| {obj} | {world} | {delay} | {fe:.3f} | {t.get('force_error_jnd', nan):.1f} | {phases} | "
      f"{late_rms} | {m.get('max_force_step_n', nan):.2f} | {t.get('correction_step_max_n', nan):.3f} | "
      f"{pushed:.0f} | {me:.2f} / {md:.2f} | {mism:.1f} |")
PY
    done
  done
done
echo
echo "runs in $OUT"
