#!/usr/bin/env python3
"""Branches a finished LWD run into one more load cycle at another time step (docs/accuracy.md).

Usage: branch_lwd_cycle.py RUN_DIR BRANCH_DIR TIME_STEP_S

The report-size step error of Delta without the seed spread: every branch starts from the same
bedded-in specimen (RUN_DIR's final checkpoint: plate at rest after its last load cycle) and
runs the protocol's next load cycle, with the preset's pulse, settle rule and cap, at
TIME_STEP_S. Branches that differ only in the step give that cycle's step error; two branches
whose steps differ by a part in a million (a change of the discretisation error far below
round-off in any quantity) give the chaotic spread of one cycle, the floor under which no step
error is resolved.

It copies RUN_DIR to BRANCH_DIR and edits the copy's definition and progress:
  procedure.json  time_step_s = TIME_STEP_S; lwd.max_measured_cycles one more than were run
  progress.json   the stage back to the load cycles (LwdStage kLwdCycles in
                  sim_core/procedures.cpp), so that the resumed run does exactly one cycle
The state is velocity Verlet's at a whole step (positions, velocities and forces at t), so a new
step from there on is consistent; the time is accumulated, not step x dt. Then run
  wetbase lwd --resume BRANCH_DIR --threads 1 --json
and read the new cycle with bench/lwd_cycles.py BRANCH_DIR (its last row) or the result's
peak_deflections_um (last value).
"""

import json
import os
import shutil
import sys

# sim_core/procedures.cpp: enum LwdStage { kLwdCompaction, kLwdLidRemoval, kLwdPlacement,
# kLwdCycles, kLwdHold, kLwdDone }.
LWD_CYCLES_STAGE = 3
LWD_DONE_STAGE = 5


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
    if definition["procedure"]["test"] != "lwd":
        sys.exit(f"{run_dir}: not an LWD run")
    if progress["stage"] != LWD_DONE_STAGE or any(
            p["name"].startswith("hold ") for p in progress["phases"]):
        sys.exit(f"{run_dir}: not a finished run without a hold (stage {progress['stage']})")
    if os.path.exists(branch_dir):
        sys.exit(f"{branch_dir}: exists")
    lwd = definition["procedure"]["lwd"]
    measured = progress["counter"] - lwd["seating_cycles"]
    lwd["max_measured_cycles"] = measured + 1
    lwd["min_measured_cycles"] = min(lwd["min_measured_cycles"], measured + 1)
    definition["time_step_s"] = time_step_s
    progress["stage"] = LWD_CYCLES_STAGE

    os.makedirs(branch_dir)
    for name in ("history.csv", progress["checkpoint_file"]):
        shutil.copy2(os.path.join(run_dir, name), os.path.join(branch_dir, name))
    with open(os.path.join(branch_dir, "procedure.json"), "w") as f:
        json.dump(definition, f, indent=1)
    with open(os.path.join(branch_dir, "progress.json"), "w") as f:
        json.dump(progress, f)
    last = progress["phases"][-1]
    print(f"{branch_dir}: load cycle {measured + 1} at dt {time_step_s:g} s from {run_dir} at "
          f"t = {last['start_s'] + last['simulated_s']:.4f} s; "
          f"run: wetbase lwd --resume {branch_dir} --threads 1 --json")


if __name__ == "__main__":
    main()
