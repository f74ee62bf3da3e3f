#!/usr/bin/env bash
# wetbase bench --export-bed on the small cached bed of cli.bench_small, then
# bench/liggghts/make_input.py on the export: every particle reaches the LIGGGHTS data file
# with its radius and velocity, and the input carries the bed's skin and step.
set -euo pipefail
exe=$1 make_input=$2 cache=$3 out=$4
rm -rf "$out" && mkdir -p "$out"
"$exe" bench --particles 300 --steps 5 --threads 1 --settle-cap 0.02 --cache-dir "$cache" \
  --export-bed "$out/bed.csv" >/dev/null
grep -q '^# container floor_z_m 0 cylinder_radius_m 0.13' "$out/bed.csv"
rows=$(grep -vc '^#\|^x_m' "$out/bed.csv")
[[ $rows -eq 300 ]] || { echo "expected 300 particle rows, got $rows"; exit 1; }
python3 "$make_input" "$out/bed.csv" "$out" 10 20
grep -q '^300 atoms$' "$out/bed.data"
atoms=$(awk '/^Atoms/{f=1; next} /^Velocities/{f=0} f && NF == 7' "$out/bed.data" | wc -l)
velocities=$(awk '/^Velocities/{f=1; next} f && NF == 7' "$out/bed.data" | wc -l)
[[ $atoms -eq 300 && $velocities -eq 300 ]] || { echo "atoms $atoms velocities $velocities"; exit 1; }
# The smallest diameter in the data file is twice the smallest exported radius.
python3 - "$out/bed.csv" "$out/bed.data" "$out/in.bench" <<'PY'
import csv, sys
rows = [r for r in csv.DictReader(l for l in open(sys.argv[1]) if not l.startswith("#"))]
rmin = min(float(r["radius_m"]) for r in rows)
lines = open(sys.argv[2]).read().split("Atoms\n\n")[1].split("\n\nVelocities")[0].splitlines()
dmin = min(float(l.split()[2]) for l in lines)
assert abs(dmin - 2 * rmin) <= 1e-15, (dmin, rmin)
inp = open(sys.argv[3]).read()
assert f"neighbor {0.4 * rmin:.9g} bin" in inp, "skin"
assert "timestep 1e-06" in inp and "run 20" in inp
print("export and LIGGGHTS input consistent:", len(rows), "particles, skin", 0.4 * rmin)
PY
