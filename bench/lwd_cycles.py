#!/usr/bin/env python3
"""Splits each LWD cycle of a run's history.csv into what the plate did
(bench/journal/validation-runs.md).

Usage: lwd_cycles.py RUN_DIR [PULSE_S]

For every seating and load cycle, from the plate height (instrument_z_m) relative to the cycle's
first row:
  lowest      the lowest height in the whole cycle: wetbase's peak deflection (result.json)
  in_loading  the lowest height while loaded, up to one settle window (10 ms) after the pulse
              ends (PULSE_S, default the report's 0.04 s): "the peak deflection during loading"
              of report eq 3, without the plate's later sinking under its own weight
  rebound     how far the plate came back up after its lowest point in the loading window
              (the largest height after it, within the cycle): the elastic part of the response
  end         the height at the cycle's end: the permanent set
and the bed's mean height change during the loading window (a heave means that particles are
pushed up around the plate, report Fig 87). Heights in um. The history is sampled every 0.5 ms
(history_interval_s), so the extremes are those of the samples.
"""

import csv
import sys


def main():
    run_dir = sys.argv[1]
    pulse_s = float(sys.argv[2]) if len(sys.argv) > 2 else 0.04
    window_s = 0.01
    cycles = {}
    order = []
    with open(run_dir + "/history.csv") as f:
        for row in csv.DictReader(f):
            name = row["phase"]
            if "cycle" not in name or not row["instrument_z_m"]:
                continue
            if name not in cycles:
                cycles[name] = []
                order.append(name)
            cycles[name].append(
                (float(row["time_s"]), float(row["instrument_z_m"]), float(row["mean_height_m"]))
            )
    print("cycle,rows,lowest_um,in_loading_um,rebound_um,end_um,bed_heave_in_loading_um")
    for name in order:
        rows = cycles[name]
        t0, z0, h0 = rows[0]
        loading = [r for r in rows if r[0] - t0 <= pulse_s + window_s]
        low_index = min(range(len(loading)), key=lambda k: loading[k][1])
        low_z = loading[low_index][1]
        after = rows[low_index:]
        rebound = max(r[1] for r in after) - low_z
        heave = max(r[2] for r in loading) - h0
        print(
            "%s,%d,%.1f,%.1f,%.1f,%.1f,%.1f"
            % (
                name,
                len(rows),
                1e6 * (z0 - min(r[1] for r in rows)),
                1e6 * (z0 - low_z),
                1e6 * rebound,
                1e6 * (z0 - rows[-1][1]),
                1e6 * heave,
            )
        )


if __name__ == "__main__":
    main()
