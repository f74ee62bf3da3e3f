#!/bin/bash
# Resumption through the command line: a run stopped mid-way (--stop-at-step, as a batch time
# limit or Ctrl-C would) and continued with --resume ends in the same state, with the same
# history and the same VTK frames, as one run straight through; the specimen cache gives the
# same state as a fresh drop. Usage: resume.sh WETBASE SCENE.json WORKDIR STOP_STEP [older]
# With "older", the stopped run's progress.json has the phase's lowest_in_loading_z_m null, as
# a phase begun by a build without it and saved again by a newer one has it (not measured).
set -euo pipefail
source "$(dirname "$0")/lib.sh"
exe=$1 scene=$2 work=$3 stop=$4 older=${5:-}
rm -rf "$work" && mkdir -p "$work"
run() { "$exe" lwd --scene "$scene" --cache-dir "$work/cache" "$@"; }
run --out "$work/fresh" --json > "$work/fresh.json"                     # drops, fills the cache
run --out "$work/straight" --vtk 20000 --json > "$work/straight.json"   # cached drop
set +e
run --out "$work/split" --vtk 20000 --stop-at-step "$stop" --json
rc=$?
set -e
expect_eq "stopped run's exit status" "$rc" 130
[ -f "$work/split/progress.json" ] || fail "the stopped run wrote no progress.json"
if [ "$older" = older ]; then
  sed -i 's/"lowest_in_loading_z_m":[^,}]*/"lowest_in_loading_z_m":null/' "$work/split/progress.json"
  grep -q '"lowest_in_loading_z_m":null' "$work/split/progress.json" ||
    fail "progress.json has no lowest_in_loading_z_m to make null"
fi
"$exe" lwd --resume "$work/split" --cache-dir "$work/cache" --json > "$work/resumed.json"
hash() { sed -n 's/.*"state_hash":"\([0-9a-f]*\)".*/\1/p' "$1"; }
a=$(hash "$work/fresh.json") b=$(hash "$work/straight.json") c=$(hash "$work/resumed.json")
echo "fresh $a cached $b resumed $c"
expect_value "fresh drop's state_hash" "$a"
expect_eq "state_hash from the cached specimen vs the fresh drop" "$b" "$a"
expect_eq "state_hash resumed vs straight" "$c" "$b"
# The resumed history is continuous (times strictly increasing) and equals the straight one.
awk -F, 'NR > 1 { if ($1 <= last) { print "history not increasing at line " NR; exit 1 } last = $1 }' \
  "$work/split/history.csv" || fail "the resumed history's times are not strictly increasing"
expect_same_file "history.csv resumed vs straight" "$work/straight/history.csv" "$work/split/history.csv"
# Every frame once, the same frames, the collection rewritten after the resume.
expect_same_file "run.pvd resumed vs straight" "$work/straight/vtk/run.pvd" "$work/split/vtk/run.pvd"
expect_same_file "VTK file list resumed vs straight" <(ls "$work/straight/vtk") <(ls "$work/split/vtk")
frames=$(grep -c '<DataSet' "$work/split/vtk/run.pvd" || true)
expect_int_ge "VTK frames in run.pvd" "$frames" 3
expect_eq "distinct frame files in run.pvd" \
  "$(grep -o 'file="[^"]*"' "$work/split/vtk/run.pvd" | sort -u | wc -l)" "$frames"
echo "history and $frames VTK frames identical"
