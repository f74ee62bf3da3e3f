#!/bin/bash
# Resumption through the command line: a run stopped mid-way (--stop-at-step, as a batch time
# limit or Ctrl-C would) and continued with --resume ends in the same state, with the same
# history and the same VTK frames, as one run straight through; the specimen cache gives the
# same state as a fresh drop. Usage: resume.sh WETBASE SCENE.json WORKDIR STOP_STEP [older]
# With "older", the stopped run's progress.json has the phase's lowest_in_loading_z_m null, as
# a phase begun by a build without it and saved again by a newer one has it (not measured).
set -euo pipefail
exe=$1 scene=$2 work=$3 stop=$4 older=${5:-}
rm -rf "$work" && mkdir -p "$work"
run() { "$exe" lwd --scene "$scene" --cache-dir "$work/cache" "$@"; }
run --out "$work/fresh" --json > "$work/fresh.json"                     # drops, fills the cache
run --out "$work/straight" --vtk 20000 --json > "$work/straight.json"   # cached drop
set +e
run --out "$work/split" --vtk 20000 --stop-at-step "$stop" --json
rc=$?
set -e
if [ "$rc" -ne 130 ]; then echo "stopped run exited $rc, expected 130"; exit 1; fi
test -f "$work/split/progress.json"
if [ "$older" = older ]; then
  sed -i 's/"lowest_in_loading_z_m":[^,}]*/"lowest_in_loading_z_m":null/' "$work/split/progress.json"
  grep -q '"lowest_in_loading_z_m":null' "$work/split/progress.json"
fi
"$exe" lwd --resume "$work/split" --cache-dir "$work/cache" --json > "$work/resumed.json"
hash() { sed -n 's/.*"state_hash":"\([0-9a-f]*\)".*/\1/p' "$1"; }
a=$(hash "$work/fresh.json") b=$(hash "$work/straight.json") c=$(hash "$work/resumed.json")
echo "fresh $a cached $b resumed $c"
[ -n "$a" ] && [ "$a" = "$b" ] && [ "$b" = "$c" ]
# The resumed history is continuous (times strictly increasing) and equals the straight one.
awk -F, 'NR > 1 { if ($1 <= last) { print "history not increasing at line " NR; exit 1 } last = $1 }' \
  "$work/split/history.csv"
cmp "$work/straight/history.csv" "$work/split/history.csv"
# Every frame once, the same frames, the collection rewritten after the resume.
cmp "$work/straight/vtk/run.pvd" "$work/split/vtk/run.pvd"
diff <(ls "$work/straight/vtk") <(ls "$work/split/vtk")
frames=$(grep -c '<DataSet' "$work/split/vtk/run.pvd")
[ "$frames" -ge 3 ] && [ "$(grep -o 'file="[^"]*"' "$work/split/vtk/run.pvd" | sort -u | wc -l)" -eq "$frames" ]
echo "history and $frames VTK frames identical"
