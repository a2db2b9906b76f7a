#!/usr/bin/env bash
# Soak benchmark (issue 7): both domains as processes for MINUTES (default 10) with `loss 1%` emulated on each
# side's receive path. Samples both processes' resident memory every SAMPLE_S seconds and reports, from the two
# summaries and the samples: the RSS trend after a warm-up (least-squares slope, KiB/min) and its growth, the
# haptic loop's worst gap against GAP_BOUND_MS, overruns, poses received/published, rejections and DDS health.
# With TELEOP=1 it is the teleoperation soak (issue 39; 30 minutes is the figure asked for): the remote world and
# its slave, the push script pushing alternately (the box goes back and forth, so it never leaves the reach), and
# per push: did it arrive, and the model's error after it — first and last ten minutes compared (no growth).
# A figure, not a test: it prints verdicts and writes soak.json, and exits non-zero only if a process failed.
#
#   tests/bench/soak.sh [MINUTES]        env: OUT_DIR, SAMPLE_S (5), WARMUP_S (60), GAP_BOUND_MS (5),
#                                             NETEM ("loss 1%"; with TELEOP "delay 40ms 2ms"), DOMAIN (140),
#                                             BUILD_DIR (build), TELEOP (0)
set -euo pipefail
cd "$(dirname "$0")/../.."
if [[ "${1:-}" == -h || "${1:-}" == --help ]]; then sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0; fi
MINUTES=${1:-10}
[[ "$MINUTES" =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "soak.sh: MINUTES must be a number, got '$MINUTES'"; exit 2; }
BIN=${BUILD_DIR:-build}/bin
[ -x "$BIN/mmt-master" ] && [ -x "$BIN/mmt-controlled" ] || { echo "soak.sh: no executables in $BIN; run ./scripts/build.sh"; exit 2; }
OUT=${OUT_DIR:-$(mktemp -d /tmp/mmt-soak.XXXXXX)}
mkdir -p "$OUT"
SAMPLE_S=${SAMPLE_S:-5}
TELEOP=${TELEOP:-0}
if [ "$TELEOP" = 1 ]; then NETEM=${NETEM:-delay 40ms 2ms}; else NETEM=${NETEM:-loss 1%}; fi
master_args=(); controlled_args=(--scenario combined)
if [ "$TELEOP" = 1 ]; then
  master_args=(--sim-script push --sim-push-pattern alternate --workspace-scale 4)
  controlled_args=(--scenario teleop)
fi
DOMAIN=${DOMAIN:-140}
SECONDS_TOTAL=$(python3 -c "print(max(1, round($MINUTES * 60)))")

echo "soak: ${SECONDS_TOTAL} s, --netem \"$NETEM\" on both sides, domain $DOMAIN; output in $OUT"
"$BIN/mmt-master" --evaluate --duration $((SECONDS_TOTAL + 3)) --domain "$DOMAIN" --netem "$NETEM seed 11" \
  "${master_args[@]}" --summary-json "$OUT/master.json" >"$OUT/master.log" 2>&1 &
master=$!
until grep -q "running on domain" "$OUT/master.log" 2>/dev/null; do kill -0 $master 2>/dev/null || break; sleep 0.1; done
"$BIN/mmt-controlled" --duration "$SECONDS_TOTAL" --domain "$DOMAIN" "${controlled_args[@]}" --netem "$NETEM seed 12" \
  --summary-json "$OUT/controlled.json" >"$OUT/controlled.log" 2>&1 &
controlled=$!
trap 'kill "$master" "$controlled" 2>/dev/null' EXIT INT TERM

rss_kib() { awk '/^VmRSS:/ {print $2}' "/proc/$1/status" 2>/dev/null || true; }
echo "t_s,master_rss_kib,controlled_rss_kib" >"$OUT/rss.csv"
start=$(date +%s)
while kill -0 "$controlled" 2>/dev/null; do
  m=$(rss_kib "$master"); c=$(rss_kib "$controlled")
  [ -n "$m" ] && [ -n "$c" ] && echo "$(( $(date +%s) - start )),$m,$c" >>"$OUT/rss.csv"
  sleep "$SAMPLE_S"
done
crc=0; wait "$controlled" || crc=$?
[ $crc -eq 0 ] || kill "$master" 2>/dev/null  # no point waiting out the master's duration
mrc=0; wait "$master" || mrc=$?
trap - EXIT INT TERM
[ $crc -eq 0 ] && [ $mrc -eq 0 ] || { echo "soak FAILED: exit codes controlled=$crc master=$mrc (logs in $OUT)"; exit 1; }

python3 - "$OUT" "${WARMUP_S:-60}" "${GAP_BOUND_MS:-5}" <<'PY'
import csv, json, sys
out, warmup, bound_ms = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
m = json.load(open(f"{out}/master.json")); c = json.load(open(f"{out}/controlled.json"))
rows = [r for r in csv.DictReader(open(f"{out}/rss.csv"))]
def trend(key):
    pts = [(float(r["t_s"]), float(r[key])) for r in rows if float(r["t_s"]) >= warmup]
    if len(pts) < 3:
        return None
    n = len(pts); mt = sum(t for t, _ in pts) / n; mv = sum(v for _, v in pts) / n
    den = sum((t - mt) ** 2 for t, _ in pts)
    slope = sum((t - mt) * (v - mv) for t, v in pts) / den if den else 0.0
    return {"slope_kib_per_min": slope * 60, "after_warmup_kib": pts[0][1], "last_kib": pts[-1][1],
            "growth_kib": pts[-1][1] - pts[0][1], "samples": n}
h = m["haptic"]
gap_ms = h["period_us"]["max"] / 1e3
report = {
    "minutes": c["duration_s"] / 60, "netem_spec": m.get("netem", {}).get("spec"),
    "rss": {"master": trend("master_rss_kib"), "controlled": trend("controlled_rss_kib")},
    "haptic": {"rate_hz": h["rate_hz"], "period_p99_us": h["period_us"]["p99"], "max_gap_ms": gap_ms,
               "gap_bound_ms": bound_ms, "within_bound": gap_ms <= bound_ms, "overruns": h["overruns"],
               "gaps_over_ms": h["gaps_over_ms"],
               "ticks": h["ticks"], "device_faults": h["device_faults"]},
    "poses": {"published": c["poses_published"], "received": m["poses_received"],
              "rejected": m["poses_rejected"], "deadline_missed": m["poses_deadline_missed"],
              "liveliness_lost": m["poses_liveliness_lost"], "stale_events": m["stale_events"]},
    "model_error_mm": m.get("model_error_mm"), "tracking_error_mm": c.get("error_mm"),
    "netem": {"master": m.get("netem"), "controlled": c.get("netem")},
}
pushes = [p for p in m.get("pushes", []) if not p.get("cut_by_end")]
if pushes:
    arrived = [p for p in pushes if p.get("remote_push_mm", 0) >= 5.0]
    third = max(1, len(pushes) // 3)
    first = [p["mismatch_mm"] for p in pushes[:third] if "mismatch_mm" in p]
    last = [p["mismatch_mm"] for p in pushes[-third:] if "mismatch_mm" in p]
    mean = lambda v: sum(v) / len(v) if v else float("nan")
    report["pushes"] = {"count": len(pushes), "arrived": len(arrived), "mismatch_first_third_mm": mean(first),
                        "mismatch_last_third_mm": mean(last)}
json.dump(report, open(f"{out}/soak.json", "w"), indent=1)
print(f"soak over {report['minutes']:.1f} min at {report['netem_spec']}:")
for name, t in report["rss"].items():
    if t is None:
        print(f"  RSS {name:10s}: too few samples after the {warmup:.0f} s warm-up"); continue
    print(f"  RSS {name:10s}: {t['after_warmup_kib']/1024:.1f} -> {t['last_kib']/1024:.1f} MiB, "
          f"trend {t['slope_kib_per_min']:+.1f} KiB/min over {t['samples']} samples")
hp = report["haptic"]
print(f"  haptic: {hp['rate_hz']:.1f} Hz, p99 period {hp['period_p99_us']:.0f} us, worst gap {gap_ms:.2f} ms "
      f"({'within' if hp['within_bound'] else 'BEYOND'} the {bound_ms:g} ms bound), {hp['overruns']} overruns")
g = hp["gaps_over_ms"]
print(f"  haptic gaps over 2 / 5 / 20 ms: {g['2']} / {g['5']} / {g['20']} of {hp['ticks']} ticks")
p = report["poses"]
print(f"  poses: {p['received']}/{p['published']} received, {p['rejected']} rejected, {p['deadline_missed']} "
      f"deadlines missed, {p['liveliness_lost']} liveliness lost, {p['stale_events']} stale events")
if m.get("model_error_mm") and c.get("error_mm"):
    print(f"  model error {m['model_error_mm']['mean']:.1f} mm mean / {m['model_error_mm']['max']:.1f} mm max; "
          f"tracking error {c['error_mm']['mean']:.2f} mm mean")
if "pushes" in report:
    q = report["pushes"]
    print(f"  pushes: {q['arrived']} of {q['count']} arrived (>= 5 mm); mismatch model vs remote "
          f"{q['mismatch_first_third_mm']:.2f} mm in the first third, {q['mismatch_last_third_mm']:.2f} mm in the last")
print(f"  written: {out}/soak.json, {out}/rss.csv")
PY
