#!/usr/bin/env python3
"""Branches a finished LWD or DCP run into more load cycles or blows at another time step or
settle tolerance (docs/accuracy.md).

Usage: branch_run.py RUN_DIR BRANCH_DIR TIME_STEP_S [--cycles K] [--settle-factor F]

The report-size step error of Delta (or of a blow's penetration) without the seed spread: every
branch starts from the same formed specimen (RUN_DIR's final checkpoint: the plate or cone at
rest after its last cycle or blow) and runs the protocol's next one, with the preset's pulse,
settle rule and cap, at TIME_STEP_S. Branches that differ only in the step give that cycle's step error; two branches
whose steps differ by a part in a million (a change of the discretisation error far below
round-off in any quantity) give the chaotic spread of one cycle, the floor under which no step
error is resolved.

--cycles K runs K more cycles (blows) instead of one; --settle-factor F multiplies the settle
tolerances (the height and speed rates, the report's 1 mm/s and 1 mm/s^2) for them, as the
study's settle ladder does (service/cmd_study.cpp). The tolerance decides when a cycle ends, so
its effect on Delta shows in the cycle after the first one run with it: K = 2 and the second
cycle's Delta.

It copies RUN_DIR to BRANCH_DIR and edits the copy's definition and progress:
  procedure.json  time_step_s = TIME_STEP_S; lwd.min_ and max_measured_cycles (or dcp.blows) K
                  more than were run; the settle tolerances x F
  progress.json   the stage back to the load cycles or blows (LwdStage kLwdCycles, DcpStage
                  kDcpBlows in sim_core/virtual_tests/procedures.cpp), so that the resumed run does exactly
                  K more
The state is velocity Verlet's at a whole step (positions, velocities and forces at t), so a new
step from there on is consistent; the time is accumulated, not step x dt. Then run
  wetbase lwd|dcp --resume BRANCH_DIR --threads 1 --json
and read the new cycles with bench/lwd_cycles.py BRANCH_DIR (its last K rows) or the result's
peak_deflections_um (last K values); the new blows are the last K of penetrations_mm.
"""

import argparse
import json
import os
import shutil
import sys

# sim_core/virtual_tests/procedures.cpp: enum LwdStage { kLwdCompaction, kLwdLidRemoval, kLwdPlacement,
# kLwdCycles, kLwdHold, kLwdDone }; enum DcpStage { kDcpCompaction, kDcpPlacement, kDcpBlows,
# kDcpHold, kDcpDone }. (repeat stage, done stage) by test.
STAGES = {"lwd": (3, 5), "dcp": (2, 4)}


def main():
    parser = argparse.ArgumentParser(usage=__doc__.split("\n\n")[1][len("Usage: "):])
    parser.add_argument("run_dir")
    parser.add_argument("branch_dir")
    parser.add_argument("time_step_s", type=float)
    parser.add_argument("--cycles", type=int, default=1)
    parser.add_argument("--settle-factor", type=float, default=1.0)
    args = parser.parse_args()
    run_dir, branch_dir, time_step_s = args.run_dir, args.branch_dir, args.time_step_s
    if not 1e-8 <= time_step_s <= 1e-5:
        sys.exit(f"TIME_STEP_S: {time_step_s!r} is outside 1e-8 to 1e-5 s")
    if not 1 <= args.cycles <= 20:
        sys.exit(f"--cycles: {args.cycles} is outside 1 to 20")
    if not 0.1 <= args.settle_factor <= 10:  # also false for NaN
        sys.exit(f"--settle-factor: {args.settle_factor!r} is outside 0.1 to 10")
    try:
        with open(os.path.join(run_dir, "procedure.json")) as f:
            definition = json.load(f)
        with open(os.path.join(run_dir, "progress.json")) as f:
            progress = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"{run_dir}: not a readable run directory ({e})")
    test = definition["procedure"]["test"]
    if test not in STAGES:
        sys.exit(f"{run_dir}: not an LWD or DCP run")
    repeat_stage, done_stage = STAGES[test]
    if progress["stage"] != done_stage or any(
            p["name"].startswith("hold ") for p in progress["phases"]):
        sys.exit(f"{run_dir}: not a finished run without a hold (stage {progress['stage']})")
    if os.path.exists(branch_dir):
        sys.exit(f"{branch_dir}: exists")
    if test == "lwd":
        lwd = definition["procedure"]["lwd"]
        done = progress["counter"] - lwd["seating_cycles"]
        # min as well: the run's own convergence rule, met already, would stop it after one.
        lwd["min_measured_cycles"] = lwd["max_measured_cycles"] = done + args.cycles
        what = "load cycle"
    else:
        dcp = definition["procedure"]["dcp"]
        done = progress["counter"]
        dcp["blows"] = done + args.cycles
        what = "blow"
    definition["time_step_s"] = time_step_s
    settle = definition["procedure"]["settle"]
    settle["height_rate_tol_m_per_s"] *= args.settle_factor
    settle["speed_rate_tol_m_per_s2"] *= args.settle_factor
    progress["stage"] = repeat_stage

    os.makedirs(branch_dir)
    for name in ("history.csv", progress["checkpoint_file"]):
        shutil.copy2(os.path.join(run_dir, name), os.path.join(branch_dir, name))
    with open(os.path.join(branch_dir, "procedure.json"), "w") as f:
        json.dump(definition, f, indent=1)
    with open(os.path.join(branch_dir, "progress.json"), "w") as f:
        json.dump(progress, f)
    last = progress["phases"][-1]
    what = f"{what} {done + 1}" + (f" to {done + args.cycles}" if args.cycles > 1 else "")
    print(f"{branch_dir}: {what} at dt {time_step_s:.9g} s, settle tolerances "
          f"x{args.settle_factor:g}, from {run_dir} at "
          f"t = {last['start_s'] + last['simulated_s']:.4f} s; "
          f"run: wetbase {test} --resume {branch_dir} --threads 1 --json")


if __name__ == "__main__":
    main()
