#!/bin/bash
# bench/branch_run.py (docs/accuracy.md): a finished LWD (DCP) run branched into K more load
# cycles (blows) at its own time step ends in the same state, with the same history and results,
# as the run made with K more straight through (K = 1 and 2). So a branch at another step
# differs from the protocol's next cycles by the step alone. A branch with the settle
# tolerances scaled ends its first cycle no earlier (tighter) or no later (looser).
# Usage: branch_cycle.sh WETBASE SCENE.json WORKDIR BRANCH_SCRIPT
set -euo pipefail
source "$(dirname "$0")/lib.sh"
exe=$1 scene=$2 work=$3 branch=$4
rm -rf "$work" && mkdir -p "$work"
test=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["procedure"]["test"])' "$scene")
# The scene measures exactly N cycles (blows); the straight runs exactly N + K.
more() {
  python3 - "$scene" "$work/more$1.json" "$1" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
p, k = d["procedure"], int(sys.argv[3])
if p["test"] == "lwd":
    assert p["lwd"]["min_measured_cycles"] == p["lwd"]["max_measured_cycles"]
    p["lwd"]["min_measured_cycles"] = p["lwd"]["max_measured_cycles"] = p["lwd"]["max_measured_cycles"] + k
else:
    p["dcp"]["blows"] += k
json.dump(d, open(sys.argv[2], "w"))
PY
}
run() { "$exe" "$test" --cache-dir "$work/cache" "$@"; }
run --scene "$scene" --out "$work/run" --json > "$work/run.json"
dt=$(python3 -c 'import json,sys; print(repr(json.load(open(sys.argv[1]))["dt_s"]))' "$work/run.json")
field() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1])).get(sys.argv[2]))' "$1" "$2"; }
if [ "$test" = lwd ]; then fields="peak_deflections_um permanent_set_um"; else fields="penetrations_mm dpi_mm_per_blow"; fi
for k in 1 2; do
  more $k
  run --scene "$work/more$k.json" --out "$work/straight$k" --json > "$work/straight$k.json"
  python3 "$branch" "$work/run" "$work/branch$k" "$dt" --cycles $k
  run --resume "$work/branch$k" --json > "$work/branch$k.json"
  for f in state_hash simulated_s $fields; do
    a=$(field "$work/straight$k.json" $f) b=$(field "$work/branch$k.json" $f)
    expect_value "K $k straight run's $f" "$a"
    expect_eq "K $k $f branch vs straight" "$b" "$a"
  done
  expect_ne "K $k branch's state_hash vs the run it branched from" \
    "$(field "$work/branch$k.json" state_hash)" "$(field "$work/run.json" state_hash)"
  # The branch's history is the run's with the new rows appended, and those rows are the
  # straight run's last ones (the straight run took the drop from the cache, so its history has
  # no drop rows: compare the tails).
  added=$(( $(wc -l < "$work/branch$k/history.csv") - $(wc -l < "$work/run/history.csv") ))
  expect_int_gt "K $k history rows the branch added" "$added" $((10 * k))
  expect_same_file "K $k branch's history head vs the run's history" \
    <(head -n "$(wc -l < "$work/run/history.csv")" "$work/branch$k/history.csv") "$work/run/history.csv"
  expect_same_file "K $k branch's new history rows vs the straight run's last rows" \
    <(tail -n "$added" "$work/branch$k/history.csv") <(tail -n "$added" "$work/straight$k/history.csv")
  echo "K $k history: $added new rows, identical"
done
# The settle factor. The scene's cycles (blows) end at their cap, so a variant with a longer cap
# lets them end by the settle rule. Branches from one state follow one trajectory until a
# tolerance is first met, so the first branched cycle (blow) ends no later with looser
# tolerances (x5) and no earlier with tighter ones (x0.2) than at x1; and the factor must act.
# (The rule is tested once per 10 ms window and the rates fall steeply, so x0.5 and x2 can end
# in the same window as x1: the tiny DCP's blow does.)
# The tiny DCP's cone settles by the rule in about half its seeds: on a 60-particle, two-layer
# bed it can bounce for over a second on a particle against the floor, a mode that the pair's
# restitution damping (set by the pair's effective mass, the particle's) barely damps. Its
# seed (4) is one in which the branched blow ends by the rule at x5 (0.24 s) before the cap
# (x1 and x0.2 reach it); seed 3 was one until the generator's particle order changed.
python3 - "$scene" "$work/long-scene.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
p = d["procedure"]
p.setdefault(p["test"], {})["cycle_cap_s" if p["test"] == "lwd" else "blow_cap_s"] = 0.4
json.dump(d, open(sys.argv[2], "w"))
PY
run --scene "$work/long-scene.json" --out "$work/long" --json > "$work/long.json"
phases_run=$(python3 -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["phases"]))' "$work/long/progress.json")
for f in 0.2 1 5; do
  python3 "$branch" "$work/long" "$work/settle$f" "$dt" --settle-factor $f
  run --resume "$work/settle$f" --json > "$work/settle$f.json"
  python3 -c 'import json,sys; t=json.load(open(sys.argv[1]))["procedure"]["settle"]; u=json.load(open(sys.argv[2]))["procedure"]["settle"]; f=float(sys.argv[3]); assert all(abs(t[k] - f * u[k]) <= 1e-12 * u[k] for k in ("height_rate_tol_m_per_s", "speed_rate_tol_m_per_s2")), (t, u)' \
    "$work/settle$f/procedure.json" "$work/long/procedure.json" $f
done
first_end() { python3 -c 'import json,sys; print("%.9f" % json.load(open(sys.argv[1]))["phases"][int(sys.argv[2])]["simulated_s"])' "$work/settle$1/progress.json" "$phases_run"; }
tight=$(first_end 0.2) base=$(first_end 1) loose=$(first_end 5)
echo "first branched phase: settle x0.2 $tight s, x1 $base s, x5 $loose s"
python3 -c 'import sys; t, b, l = map(float, sys.argv[1:]); assert t >= b >= l and t > l, (t, b, l)' "$tight" "$base" "$loose"
# What the branch refuses: an existing directory, a step out of range, a run not finished.
# (Not "! cmd": set -e ignores a negated command's status.)
refused() { if python3 "$branch" "$@" 2>/dev/null; then echo "accepted: $*"; exit 1; fi; }
refused "$work/run" "$work/branch1" "$dt"
refused "$work/run" "$work/other" "$dt" --cycles 0
refused "$work/run" "$work/other" "$dt" --settle-factor nan
refused "$work/run" "$work/other" 1
set +e
run --scene "$scene" --out "$work/unfinished" --stop-at-step 2000 --json > /dev/null 2>&1
rc=$?
set -e
expect_eq "stopped run's exit status" "$rc" 130
refused "$work/unfinished" "$work/other" "$dt"
refused "$work/no-such-run" "$work/other" "$dt"
echo "$test branch at the run's own step = the straight run's next"
