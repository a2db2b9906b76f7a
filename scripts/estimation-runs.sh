#!/usr/bin/env bash
# The estimation experiment repeated (docs/estimation.md): RUNS runs (default 10) of 40 s of forward pushes at
# 40 ms each way against a mismatched remote world (μ 0.8 and twice the library's mass: 0.60 kg), each on its own
# DDS domain. Per run: the estimate at the end, when it first was confident, which push first felt the learned
# friction force (pushes[i].model_revision >= 1) and which the learned split of μ and m (>= the controlled
# summary's estimation[0].split_revision), and the last push's force error; then how many runs met the contract
# (the confident split at the master within the first three pushes, μ within 10 %, mass within 15 %).
# Environment: RUNS, SECONDS_PER_RUN (default 40), OUT_DIR, CONTROLLED_ARGS and MASTER_ARGS (further options for
# every run's nodes, e.g. CONTROLLED_ARGS="--object ycb-sugar-box").
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh >/tmp/mmt-build.log 2>&1 || { tail -30 /tmp/mmt-build.log; echo "build failed"; exit 1; }
BIN=${BUILD_DIR:-build}/bin
OUT=${OUT_DIR:-$(mktemp -d /tmp/mmt-estimation.XXXXXX)}
RUNS=${RUNS:-10}
mkdir -p "$OUT"
RUN_S=${SECONDS_PER_RUN:-40}
echo "| run | μ | mass (kg) | confident after (s) | first push felt with μ·m / with μ and m | last push force error (N) | met |"
echo "|---|---|---|---|---|---|---|"
for run in $(seq 1 "$RUNS"); do
  dir="$OUT/run$run"
  mkdir -p "$dir"
  domain=$((160 + run % 60))
  netem=(--netem "delay 40ms 2ms")
  "$BIN/mmt-master" --duration $((RUN_S + 2)) --domain $domain --sim-script push --evaluate "${netem[@]}" \
    ${MASTER_ARGS:-} --summary-json "$dir/master.json" >"$dir/master.log" 2>&1 &
  master=$!
  sleep 1
  "$BIN/mmt-controlled" --duration "$RUN_S" --domain $domain --scenario teleop --world-friction 0.8 \
    --world-mass-scale 2 "${netem[@]}" ${CONTROLLED_ARGS:-} --summary-json "$dir/controlled.json" >"$dir/controlled.log" 2>&1 ||
    echo "controlled failed: $dir" >&2
  wait $master || echo "master failed: $dir" >&2
  python3 - "$dir" "$run" <<'PY'
import json, sys, os
d, run = sys.argv[1:]
def load(n):
    try: return json.load(open(os.path.join(d, n)))
    except Exception: return {}
c, m = load('controlled.json'), load('master.json')
e = (c.get('estimation') or [{}])[0]
mu, mass, conf = e.get('friction', float('nan')), e.get('mass_kg', float('nan')), e.get('converged_after_s')
conf = -1.0 if conf is None else conf  # never confident
pushes = m.get('pushes') or []
split = e.get('split_revision', 0) or 10**9
first = next((i + 1 for i, p in enumerate(pushes) if p.get('model_revision', 0) >= 1), None)
both = next((i + 1 for i, p in enumerate(pushes) if p.get('model_revision', 0) >= split), None)
last = pushes[-1].get('force_error_rms_n', float('nan')) if pushes else float('nan')
met = both is not None and both <= 3 and abs(mu - 0.8) <= 0.08 and abs(mass - 0.6) <= 0.09
print(f"| {run} | {mu:.3f} | {mass:.3f} | {conf:.1f} | {first or 'none'} / {both or 'none'} | {last:.2f} | {'yes' if met else 'no'} |")
PY
done | tee "$OUT/table.md"
met=$(grep -c '| yes |$' "$OUT/table.md" || true)
echo
echo "$met of $RUNS runs met the contract (runs in $OUT)"
