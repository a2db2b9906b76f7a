#!/usr/bin/env bash
# A picture of one teleoperation session, from the master's --log DIR (docs/teleoperation.md): what a user looks
# at first when transparency is in doubt. Writes DIR/session.png with three panels over the run:
#   1. the force the operator felt against the force the slave met for the same command (transparency.csv, paired
#      by command: the x axis is the command's tick, s), along the push (x) and in magnitude;
#   2. the local model's push against the remote one (model.csv: the model's and the truth's x, evaluation only);
#   3. the model's error against the truth (model.csv), mm.
# Usage: scripts/session-plot.sh DIR   (needs gnuplot; the master must have run with --log DIR and --evaluate).
set -euo pipefail
[ $# -eq 1 ] || { echo "usage: $0 DIR   (the master's --log DIR)" >&2; exit 2; }
dir=$1
# model.csv and haptic.csv need rows (a header alone is an empty run); transparency.csv has none without a slave,
# and then the force panel says so instead of gnuplot failing half way.
for f in model.csv haptic.csv transparency.csv; do
  [ -s "$dir/$f" ] || { echo "session-plot: $dir/$f is missing or empty: run mmt-master with --log $dir --evaluate (and a slave)" >&2; exit 2; }
done
for f in model.csv haptic.csv; do
  [ "$(wc -l <"$dir/$f")" -ge 2 ] || { echo "session-plot: $dir/$f has no rows (header only): run mmt-master with --log $dir --evaluate beside an mmt-controlled on the same --domain" >&2; exit 2; }
done
command -v gnuplot >/dev/null || { echo "session-plot: gnuplot is not installed (apt install gnuplot-nox)" >&2; exit 2; }
# One time axis, s from the first model sample: each paired command (its tick) gets the stamp haptic.csv gives
# that tick (both wall-clock ns).
m0=$(awk -F, 'NR == 2 {print $1; exit}' "$dir/model.csv")
paired=$(mktemp)
trap 'rm -f "$paired"' EXIT
awk -F, -v OFS=, -v m0="$m0" 'FNR == 1 {next} NR == FNR {t[$1] = $2; next}
  ($1 in t) {print (t[$1] - m0) / 1e9, $2, $6, $10}' "$dir/haptic.csv" "$dir/transparency.csv" >"$paired"
if [ -s "$paired" ]; then
  force_panel="plot '$paired' using 1:(-\$2) with dots title 'felt, along the push (-x)', \
     '' using 1:(-\$3) with dots title 'slave, along the push (-x)', '' using 1:4 with dots title '|felt - slave|'"
else  # a master without a slave (or a run too short to pair a command)
  echo "session-plot: no command was paired with a slave state (transparency.csv has no rows): the force panel is empty" >&2
  force_panel="set label 1 'no slave in this session: no command paired with a slave state' at graph 0.5,0.5 center
set yrange [-1:1]
plot 0 lc rgb '#cccccc' notitle
unset label 1
set autoscale y"
fi
tmax=$(awk -F, -v m0="$m0" 'NR > 1 {t = ($1 - m0) / 1e9} END {print t}' "$dir/model.csv")
x0=$(awk -F, 'NR == 2 {print $3; exit}' "$dir/model.csv")
r0=$(awk -F, 'NR == 2 {print $6; exit}' "$dir/model.csv")
gnuplot <<EOF
set datafile separator ','
set terminal pngcairo size 1000,900
set output '$dir/session.png'
set multiplot layout 3,1 title 'mmt session: $dir'
set grid
set key top left
set xrange [0:$tmax]
set ylabel 'force (N)'
$force_panel
set ylabel 'push (mm)'
plot '$dir/model.csv' every ::1 using ((\$1 - $m0) / 1e9):((\$3 - $x0) * 1000) with lines title 'local model x', \
     '' every ::1 using ((\$1 - $m0) / 1e9):((\$6 - $r0) * 1000) with lines title 'remote (truth) x'
set ylabel 'model error (mm)'
set xlabel 'time (s)'
plot '$dir/model.csv' every ::1 using ((\$1 - $m0) / 1e9):9 with lines title 'model vs truth'
unset multiplot
EOF
echo "wrote $dir/session.png"
