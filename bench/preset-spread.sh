#!/usr/bin/env bash
# Seed-to-seed spread of one preset: wetbase TEST --preset PRESET --seed k --json for k = 1..N,
# one run at a time, each with a fresh specimen cache (so each wall time includes its drop), into
# bench/results/preset-spread/PRESET-TEST.jsonl (one result object per line, after a comment
# line with the machine and commit). sim::preset_figures quotes the mean, sd and wall times of
# these files and tests/sim_core/virtual_tests/test_preset_figures.cpp recomputes them.
# Usage: bench/preset-spread.sh PRESET lwd|dcp [N=5] [build dir]
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/common.sh
preset=$1 test=$2 seeds=${3:-5}
exe="${4:-build}/service/wetbase"
work=$(mktemp -d /tmp/wetbase-spread.XXXXXX)
out=bench/results/preset-spread/$preset-$test.jsonl
mkdir -p "$(dirname "$out")"
echo "# $(machine_description); $(git rev-parse --short HEAD 2>/dev/null || echo unknown); bench/preset-spread.sh $preset $test $seeds; 1 thread" > "$out"
for seed in $(seq 1 "$seeds"); do
  "$exe" "$test" --preset "$preset" --seed "$seed" --threads 1 --cache-dir "$work/cache-$seed" --json >> "$out"
done
rm -rf "$work"
python3 - "$out" <<'PY'
import json, statistics, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if not l.startswith("#")]
key = "deflection_um" if rows[0]["test"] == "lwd" else "dpi_mm_per_blow"
v = [r[key] for r in rows]
print("%s: mean %.4g, sd %.4g (%.1f %%), wall %.1f-%.1f s" % (key, statistics.mean(v), statistics.stdev(v),
      100 * statistics.stdev(v) / statistics.mean(v), min(r["wall_s"] for r in rows), max(r["wall_s"] for r in rows)))
PY
