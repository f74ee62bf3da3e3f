#!/usr/bin/env bash
# Dense-bed throughput at 1 and 2 threads, alternating (1 2 1 2 ...), REPS pairs, STEPS steps.
# Writes bench/results/dense-bed.csv (one row per run) and prints the medians.
# Usage: bench/dense-bed.sh [REPS=3] [STEPS=2000]   (builds nothing: run scripts/build.sh first)
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/common.sh
reps=${1:-3}
steps=${2:-2000}
exe=${WETBASE_EXE:-build/service/wetbase}
out=bench/results/dense-bed.csv
machine=$(machine_description)
echo "# machine: $machine" > "$out"
echo "# command: bench/dense-bed.sh $reps $steps ($(git rev-parse --short HEAD 2>/dev/null || echo unknown))" >> "$out"
echo "run,threads,steps,particle_steps_per_s,contacts_per_particle,neighbor_candidates_per_particle,ns_per_contact,rebuilds_per_1000_steps,state_hash" >> "$out"
"$exe" bench --steps 10 >/dev/null  # make sure the settled bed is cached before timing
for r in $(seq 1 "$reps"); do
  for t in 1 2; do
    j=$("$exe" bench --steps "$steps" --threads "$t" --json 2>/dev/null)
    python3 - "$r" "$t" "$j" >> "$out" <<'PY'
import json, sys
r, t, j = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
print(",".join(str(x) for x in [r, t, j["steps"], round(j["particle_steps_per_s"]), round(j["contacts_per_particle"], 3),
      round(j["neighbor_candidates_per_particle"], 3), round(j["ns_per_contact"], 1), round(j["rebuilds_per_1000_steps"], 2), j["state_hash"]]))
PY
  done
done
for t in 1 2; do
  m=$(awk -F, -v t="$t" '!/^#/ && $2 == t {print $4}' "$out" | median)
  echo "threads $t: median $m particle-steps/s"
done
echo "written $out"
