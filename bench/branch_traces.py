#!/usr/bin/env python3
"""The plate's deflection in the last cycle of bench/branch_run.py's branches, branch by branch.

Usage: branch_traces.py BASE_BRANCH_DIR OTHER_BRANCH_DIR...

Prints CSV: the time into the branched cycle (ms), BASE's plate deflection from the cycle's
start (um), and for each other branch how far BASE's plate height lies above it (um), at the
history's samples (every history_interval_s of the run's procedure) that all branches share. A step error shows where the branches
that differ in step part earlier and further than two branches that differ by a part in a
million (the chaotic floor, docs/accuracy.md).
"""

import csv
import json
import sys


def plate_heights(branch_dir, start_s, interval_s):
    """instrument_z_m by sample index (time / interval_s) from the cycle's start on."""
    heights = {}
    with open(branch_dir + "/history.csv") as f:
        for row in csv.DictReader(f):
            t = float(row["time_s"])
            if t >= start_s - 1e-7:
                heights[round(t / interval_s)] = float(row["instrument_z_m"])
    return heights


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__.split("\n\n")[1])
    base, others = sys.argv[1], sys.argv[2:]
    with open(base + "/result.json") as f:
        start_s = json.load(f)["phases"][-1]["start_s"]
    with open(base + "/procedure.json") as f:
        interval_s = json.load(f)["procedure"]["history_interval_s"]
    a = plate_heights(base, start_s, interval_s)
    rest = [plate_heights(o, start_s, interval_s) for o in others]
    samples = sorted(set(a).intersection(*(set(h) for h in rest)))
    out = csv.writer(sys.stdout, lineterminator="\n")
    out.writerow(["t_ms", "deflection_um"] +
                 ["base_minus_" + o.rstrip("/").split("/")[-1] + "_um" for o in others])
    for k in samples:
        out.writerow([f"{(k * interval_s - start_s) * 1e3:.1f}", f"{1e6 * (a[samples[0]] - a[k]):.3f}"] +
                     [f"{1e6 * (a[k] - h[k]):.4f}" for h in rest])


if __name__ == "__main__":
    main()
