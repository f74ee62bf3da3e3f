#!/bin/bash
# bench/branch_lwd_cycle.py (docs/accuracy.md): a finished LWD run branched into one more load
# cycle at its own time step ends in the same state, with the same history and deflections, as
# the run made with one more measured cycle straight through. So a branch at another step
# differs from the protocol's next cycle by the step alone.
# Usage: branch_cycle.sh WETBASE SCENE.json WORKDIR BRANCH_SCRIPT
set -euo pipefail
exe=$1 scene=$2 work=$3 branch=$4
rm -rf "$work" && mkdir -p "$work"
# The scene measures exactly two cycles; the straight run exactly three.
python3 - "$scene" "$work/three.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["procedure"]["lwd"]["min_measured_cycles"] = 3
d["procedure"]["lwd"]["max_measured_cycles"] = 3
json.dump(d, open(sys.argv[2], "w"))
PY
run() { "$exe" lwd --cache-dir "$work/cache" "$@"; }
run --scene "$scene" --out "$work/two" --json > "$work/two.json"
run --scene "$work/three.json" --out "$work/three" --json > "$work/three-result.json"
dt=$(python3 -c 'import json,sys; print(repr(json.load(open(sys.argv[1]))["dt_s"]))' "$work/two.json")
python3 "$branch" "$work/two" "$work/branch" "$dt"
run --resume "$work/branch" --json > "$work/branch.json"
field() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])' "$1" "$2"; }
for f in state_hash peak_deflections_um permanent_set_um simulated_s; do
  a=$(field "$work/three-result.json" $f) b=$(field "$work/branch.json" $f)
  echo "$f: straight $a branch $b"
  [ "$a" = "$b" ]
done
[ "$(field "$work/two.json" state_hash)" != "$(field "$work/branch.json" state_hash)" ]
# The branch's history is the run's with the third cycle's rows appended, and those rows are the
# straight run's last ones (the straight run took the drop from the cache, so its history has no
# drop rows: compare the tails).
added=$(( $(wc -l < "$work/branch/history.csv") - $(wc -l < "$work/two/history.csv") ))
[ "$added" -gt 10 ]
cmp <(head -n "$(wc -l < "$work/two/history.csv")" "$work/branch/history.csv") "$work/two/history.csv"
cmp <(tail -n "$added" "$work/branch/history.csv") <(tail -n "$added" "$work/three/history.csv")
echo "history: $added rows of the third cycle, identical"
# What the branch refuses: an unfinished run, a step out of range, an existing directory.
! python3 "$branch" "$work/two" "$work/branch" "$dt" 2>/dev/null
! python3 "$branch" "$work/two" "$work/other" 1 2>/dev/null
echo "branch at the run's own step = the straight run's third cycle"
