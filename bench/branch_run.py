#!/usr/bin/env python3
"""Branches a finished LWD or DCP run into one more load cycle or blow at another time step
(docs/accuracy.md).

Usage: branch_run.py RUN_DIR BRANCH_DIR TIME_STEP_S

The report-size step error of Delta (or of a blow's penetration) without the seed spread: every
branch starts from the same formed specimen (RUN_DIR's final checkpoint: the plate or cone at
rest after its last cycle or blow) and runs the protocol's next one, with the preset's pulse,
settle rule and cap, at TIME_STEP_S. Branches that differ only in the step give that cycle's step error; two branches
whose steps differ by a part in a million (a change of the discretisation error far below
round-off in any quantity) give the chaotic spread of one cycle, the floor under which no step
error is resolved.

It copies RUN_DIR to BRANCH_DIR and edits the copy's definition and progress:
  procedure.json  time_step_s = TIME_STEP_S; lwd.max_measured_cycles (or dcp.blows) one more
                  than were run
  progress.json   the stage back to the load cycles or blows (LwdStage kLwdCycles, DcpStage
                  kDcpBlows in sim_core/procedures.cpp), so that the resumed run does exactly
                  one more
The state is velocity Verlet's at a whole step (positions, velocities and forces at t), so a new
step from there on is consistent; the time is accumulated, not step x dt. Then run
  wetbase lwd|dcp --resume BRANCH_DIR --threads 1 --json
and read the new cycle with bench/lwd_cycles.py BRANCH_DIR (its last row) or the result's
peak_deflections_um (last value); the new blow is the last of penetrations_mm.
"""

import json
import os
import shutil
import sys

# sim_core/procedures.cpp: enum LwdStage { kLwdCompaction, kLwdLidRemoval, kLwdPlacement,
# kLwdCycles, kLwdHold, kLwdDone }; enum DcpStage { kDcpCompaction, kDcpPlacement, kDcpBlows,
# kDcpHold, kDcpDone }. (repeat stage, done stage) by test.
STAGES = {"lwd": (3, 5), "dcp": (2, 4)}


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__.split("\n\n")[1])
    run_dir, branch_dir, step_text = sys.argv[1:]
    time_step_s = float(step_text)
    if not 1e-8 <= time_step_s <= 1e-5:
        sys.exit(f"TIME_STEP_S: {step_text} is outside 1e-8 to 1e-5 s")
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
        lwd["max_measured_cycles"] = done + 1  # min_measured_cycles <= done already
        what = "load cycle"
    else:
        dcp = definition["procedure"]["dcp"]
        done = progress["counter"]
        dcp["blows"] = done + 1
        what = "blow"
    definition["time_step_s"] = time_step_s
    progress["stage"] = repeat_stage

    os.makedirs(branch_dir)
    for name in ("history.csv", progress["checkpoint_file"]):
        shutil.copy2(os.path.join(run_dir, name), os.path.join(branch_dir, name))
    with open(os.path.join(branch_dir, "procedure.json"), "w") as f:
        json.dump(definition, f, indent=1)
    with open(os.path.join(branch_dir, "progress.json"), "w") as f:
        json.dump(progress, f)
    last = progress["phases"][-1]
    print(f"{branch_dir}: {what} {done + 1} at dt {time_step_s:.9g} s from {run_dir} at "
          f"t = {last['start_s'] + last['simulated_s']:.4f} s; "
          f"run: wetbase {test} --resume {branch_dir} --threads 1 --json")


if __name__ == "__main__":
    main()
