#!/usr/bin/env python3
"""Per-segment summary of a run's hold (`wetbase lwd|dcp --hold-until T`, docs/accuracy.md).

Usage: hold_history.py RUN_DIR

For each `hold k` phase in RUN_DIR/history.csv (rows every 0.5 ms): its time span, the mean and
largest kinetic energy of particles and bodies, the bed's mean height and mean speed at its end,
and the instrument's height at its end. A specimen at rest stays finite, does not gain energy
from one segment to the next, and does not drift; result.json's "hold" gives the same check
over the whole hold.
"""

import csv
import sys


def main():
    segments = {}
    order = []
    with open(sys.argv[1] + "/history.csv") as f:
        for row in csv.DictReader(f):
            if not row["phase"].startswith("hold "):
                continue
            if row["phase"] not in segments:
                segments[row["phase"]] = []
                order.append(row["phase"])
            segments[row["phase"]].append(row)
    print(
        "segment,start_s,end_s,rows,kinetic_energy_mean_J,kinetic_energy_max_J,"
        "mean_height_end_mm,mean_speed_end_mm_per_s,instrument_z_end_mm"
    )
    for name in order:
        rows = segments[name]
        energy = [float(r["kinetic_energy_J"]) for r in rows]
        last = rows[-1]
        instrument = last["instrument_z_m"]
        print(
            "%s,%.4f,%.4f,%d,%.4e,%.4e,%.4f,%.4f,%s"
            % (
                name,
                float(rows[0]["time_s"]),
                float(last["time_s"]),
                len(rows),
                sum(energy) / len(energy),
                max(energy),
                1e3 * float(last["mean_height_m"]),
                1e3 * float(last["mean_speed_m_per_s"]),
                "%.4f" % (1e3 * float(instrument)) if instrument else "",
            )
        )


if __name__ == "__main__":
    main()
