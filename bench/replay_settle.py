#!/usr/bin/env python3
"""Replays the drop's settle criterion on a run's history.csv with either velocity measure
(docs/virtual-tests.md, "Which velocity").

Usage: replay_settle.py RUN_DIR [PHASE]

The run's settle monitor (sim_core/virtual_tests/settle.hpp) averages the bed's mean height and mean speed
|v| over 10 ms windows of 1 ms sub-samples and calls the bed settled when, between successive
windows, the height changes by less than 1 mm/s and the speed by less than 1 mm/s^2. The
report's PFC macro tracks the mean vertical velocity instead (dp_avgv). The history holds the
mean height and mean speed every 0.5 ms, not the vertical velocity, so the vertical velocity is
taken as the central difference of the mean height (exact for a fixed set of particles, up to
the sampling). The replay's windows cannot be aligned with the run's exactly, so each measure
is replayed with the windows starting at 0, 3, 6 and 9 ms; the spread shows how marginal the
criterion is. Prints, for each offset, the time into the phase at which each measure settles,
or '-' when it does not within the phase.
"""

import csv
import sys

WINDOW_MS = 10
HEIGHT_RATE_TOL_M_PER_S = 1e-3
SPEED_RATE_TOL_M_PER_S2 = 1e-3


def settled_at(time_s, height_m, velocity, row_at_ms, offset_ms):
    """Time at which the windowed criterion first holds, or None."""
    previous = None
    k = 1
    while True:
        rows = [row_at_ms.get(WINDOW_MS * k + j + offset_ms) for j in range(WINDOW_MS)]
        if any(r is None for r in rows):
            return None
        mean_height = sum(height_m[r] for r in rows) / WINDOW_MS
        mean_velocity = sum(velocity[r] for r in rows) / WINDOW_MS
        if previous is not None:
            span_s = WINDOW_MS * 1e-3
            height_rate = abs(mean_height - previous[0]) / span_s
            velocity_rate = abs(mean_velocity - previous[1]) / span_s
            if height_rate < HEIGHT_RATE_TOL_M_PER_S and velocity_rate < SPEED_RATE_TOL_M_PER_S2:
                return time_s[rows[-1]]
        previous = (mean_height, mean_velocity)
        k += 1


def main():
    run_dir = sys.argv[1]
    phase = sys.argv[2] if len(sys.argv) > 2 else "drop"
    with open(run_dir + "/history.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["phase"] == phase]
    if len(rows) < 3:
        sys.exit(f"replay_settle.py: no rows of phase '{phase}' in {run_dir}/history.csv")
    start_s = float(rows[0]["time_s"])
    time_s = [float(r["time_s"]) - start_s for r in rows]
    height_m = [float(r["mean_height_m"]) for r in rows]
    speed = [float(r["mean_speed_m_per_s"]) for r in rows]
    vertical = [0.0] * len(rows)
    for i in range(1, len(rows) - 1):
        vertical[i] = (height_m[i + 1] - height_m[i - 1]) / (time_s[i + 1] - time_s[i - 1])
    # One row per millisecond, the one nearest it (interior rows only: the ends lack a
    # central difference).
    row_at_ms = {}
    for i in range(1, len(rows) - 1):
        ms = round(time_s[i] * 1000)
        if abs(time_s[i] * 1000 - ms) < 0.26:
            row_at_ms.setdefault(ms, i)

    def fmt(t):
        return "-" if t is None else f"{t:.3f}"

    print(f"{run_dir}: phase '{phase}' ran {time_s[-1]:.3f} s")
    print("offset_ms  mean_speed_s  mean_vertical_velocity_s")
    for offset_ms in (0, 3, 6, 9):
        a = settled_at(time_s, height_m, speed, row_at_ms, offset_ms)
        b = settled_at(time_s, height_m, vertical, row_at_ms, offset_ms)
        print(f"{offset_ms:9d}  {fmt(a):>12}  {fmt(b):>24}")


if __name__ == "__main__":
    main()
