#!/usr/bin/env python3
"""Summarises bench/precision-pairs.sh: per seed, single minus double and floor minus double.

Usage: precision_pairs.py RESULTS.jsonl

The floor run differs from double by a step a part in a million longer: a perturbation far
below any discretisation effect, so its difference from double is what round-off alone does to
the protocol. Single precision is harmless to a quantity where its differences are of the same
size (rms) and show no bias (their mean within two standard errors of zero).
"""
import json
import math
import statistics
import sys


def quantities(r):
    q = {"solid fraction": r["solid_fraction"], "fill height (mm)": r["fill_height_mm"]}
    if r["test"] == "lwd":
        q["Delta (um)"] = r["deflection_um"]
        q["E_LWD (MPa)"] = r["modulus_MPa"]
    else:
        q["DPI (mm/blow)"] = r["dpi_mm_per_blow"]
    return q


def main():
    rows = [json.loads(l) for l in open(sys.argv[1]) if not l.startswith("#")]
    by_seed = {}
    for r in rows:
        by_seed.setdefault(r["seed"], {})[r["variant"]] = r
    seeds = sorted(s for s, v in by_seed.items() if {"double", "single", "floor"} <= set(v))
    names = list(quantities(rows[0]))
    print("seed," + ",".join("%s double,single-double,floor-double" % n for n in names))
    diffs = {n: {"single": [], "floor": []} for n in names}
    doubles = {n: [] for n in names}
    for s in seeds:
        q = {v: quantities(by_seed[s][v]) for v in ("double", "single", "floor")}
        cells = []
        for n in names:
            d = q["double"][n]
            doubles[n].append(d)
            for v in ("single", "floor"):
                diffs[n][v].append(q[v][n] - d)
            cells += ["%.6g" % d, "%+.4g" % (q["single"][n] - d), "%+.4g" % (q["floor"][n] - d)]
        print("%d,%s" % (s, ",".join(cells)))
    k = len(seeds)
    print("# %d seeds; rms and mean of the differences, %% of the double runs' mean; seed sd for scale" % k)
    for n in names:
        mean_double = statistics.mean(doubles[n])
        scale = 100.0 / abs(mean_double) if mean_double else float("nan")
        out = []
        for v in ("single", "floor"):
            d = diffs[n][v]
            rms = math.sqrt(sum(x * x for x in d) / k)
            se = statistics.stdev(d) / math.sqrt(k) if k > 1 else float("nan")
            out.append("%s rms %.3g %%, mean %+.3g %% +/- %.3g %%" %
                       (v, rms * scale, statistics.mean(d) * scale, se * scale))
        sd = statistics.stdev(doubles[n]) * scale if k > 1 else float("nan")
        print("# %s: %s; seed sd %.3g %%" % (n, "; ".join(out), sd))
    walls = {v: [by_seed[s][v]["wall_s"] for s in seeds] for v in ("double", "single", "floor")}
    print("# wall (s, runs side by side): " + ", ".join(
        "%s median %.1f" % (v, statistics.median(w)) for v, w in walls.items()))


if __name__ == "__main__":
    main()
