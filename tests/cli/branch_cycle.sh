#!/bin/bash
# bench/branch_run.py (docs/accuracy.md): a finished LWD (DCP) run branched into one more load
# cycle (blow) at its own time step ends in the same state, with the same history and results,
# as the run made with one more cycle (blow) straight through. So a branch at another step
# differs from the protocol's next cycle by the step alone.
# Usage: branch_cycle.sh WETBASE SCENE.json WORKDIR BRANCH_SCRIPT
set -euo pipefail
exe=$1 scene=$2 work=$3 branch=$4
rm -rf "$work" && mkdir -p "$work"
test=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["procedure"]["test"])' "$scene")
# The scene measures exactly N cycles (blows); the straight run exactly N + 1.
python3 - "$scene" "$work/more.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
p = d["procedure"]
if p["test"] == "lwd":
    assert p["lwd"]["min_measured_cycles"] == p["lwd"]["max_measured_cycles"]
    p["lwd"]["min_measured_cycles"] = p["lwd"]["max_measured_cycles"] = p["lwd"]["max_measured_cycles"] + 1
else:
    p["dcp"]["blows"] += 1
json.dump(d, open(sys.argv[2], "w"))
PY
run() { "$exe" "$test" --cache-dir "$work/cache" "$@"; }
run --scene "$scene" --out "$work/run" --json > "$work/run.json"
run --scene "$work/more.json" --out "$work/straight" --json > "$work/straight.json"
dt=$(python3 -c 'import json,sys; print(repr(json.load(open(sys.argv[1]))["dt_s"]))' "$work/run.json")
python3 "$branch" "$work/run" "$work/branch" "$dt"
run --resume "$work/branch" --json > "$work/branch.json"
field() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1])).get(sys.argv[2]))' "$1" "$2"; }
if [ "$test" = lwd ]; then fields="peak_deflections_um permanent_set_um"; else fields="penetrations_mm dpi_mm_per_blow"; fi
for f in state_hash simulated_s $fields; do
  a=$(field "$work/straight.json" $f) b=$(field "$work/branch.json" $f)
  echo "$f: straight $a branch $b"
  [ "$a" = "$b" ] && [ "$a" != None ]
done
[ "$(field "$work/run.json" state_hash)" != "$(field "$work/branch.json" state_hash)" ]
# The branch's history is the run's with the new rows appended, and those rows are the straight
# run's last ones (the straight run took the drop from the cache, so its history has no drop
# rows: compare the tails).
added=$(( $(wc -l < "$work/branch/history.csv") - $(wc -l < "$work/run/history.csv") ))
[ "$added" -gt 10 ]
cmp <(head -n "$(wc -l < "$work/run/history.csv")" "$work/branch/history.csv") "$work/run/history.csv"
cmp <(tail -n "$added" "$work/branch/history.csv") <(tail -n "$added" "$work/straight/history.csv")
echo "history: $added new rows, identical"
# What the branch refuses: an existing directory, a step out of range, a run not finished.
# (Not "! cmd": set -e ignores a negated command's status.)
refused() { if python3 "$branch" "$@" 2>/dev/null; then echo "accepted: $*"; exit 1; fi; }
refused "$work/run" "$work/branch" "$dt"
refused "$work/run" "$work/other" 1
set +e
run --scene "$scene" --out "$work/unfinished" --stop-at-step 2000 --json > /dev/null 2>&1
rc=$?
set -e
[ "$rc" -eq 130 ]
refused "$work/unfinished" "$work/other" "$dt"
refused "$work/no-such-run" "$work/other" "$dt"
echo "$test branch at the run's own step = the straight run's next"
