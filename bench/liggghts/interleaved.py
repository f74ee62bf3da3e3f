#!/usr/bin/env python3
"""wetbase against LIGGGHTS with both taking turns on the same core(s) (bench/vs-liggghts.sh
INTERLEAVE=1).

Usage: interleaved.py BED.csv WETBASE_EXE STEPS THREADS ROUNDS [--bench-args "..."]

Alternating whole runs, as bench/vs-liggghts.sh does, compares the two codes at different
moments of a VM whose speed drifts by 15-40 % from run to run. Here LIGGGHTS (one rank, or
THREADS MPI ranks) runs STEPS steps after 200 warm-up steps while wetbase benches run back to
back beside it, and the two take turns every 50 ms (the other's process group is stopped with
SIGSTOP), as bench/ab_interleaved.py does for two wetbase builds. Each code's throughput is
per CPU second:
- wetbase's from its own `particle_steps_per_cpu_s` (the timed steps only);
- LIGGGHTS' from the CPU time of its process group (os.wait4) less that of a run of the same
  input with the timed run set to 0 steps (reading the bed, the warm-up), measured alone
  just before.
With several threads or ranks both codes' CPU time includes their waiting (libgomp's and
OpenMPI's both spin), so the two-thread figure is a ratio per CPU second. Every process of a
code's session is stopped and continued (mpirun gives each rank a process group of its own).

Prints one CSV row per round and the median ratio.
"""
import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
WARMUP = 200


def liggghts_command(ranks):
    if ranks == 1:
        return ["liggghts", "-in", "in.bench", "-log", "none"]
    return ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(ranks), "liggghts",
            "-in", "in.bench", "-log", "none"]


def signal_session(leader, sig):
    """Sends sig to every process of leader's session: mpirun puts each rank in a process
    group of its own, so stopping mpirun's group would leave the ranks running."""
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[3]) == leader.pid:  # state, ppid, pgrp, session
            try:
                os.kill(int(entry), sig)
            except ProcessLookupError:
                pass


def cpu_of(proc):
    """Waits for proc; returns its CPU seconds, its waited-for children's included."""
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        sys.exit(f"interleaved.py: {proc.args[0]} exited with {proc.returncode}")
    return usage.ru_utime + usage.ru_stime


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("bed")
    parser.add_argument("wetbase")
    parser.add_argument("steps", type=int)
    parser.add_argument("threads", type=int)
    parser.add_argument("rounds", type=int)
    parser.add_argument("--bench-args", default="")
    parser.add_argument("--slice", type=float, default=0.05)
    args = parser.parse_args()
    if args.steps < 1 or args.threads < 1 or args.rounds < 1:
        sys.exit("interleaved.py: STEPS, THREADS and ROUNDS must be >= 1")
    cpus = "1" if args.threads == 1 else f"0-{(os.cpu_count() or 1) - 1}"
    work = tempfile.mkdtemp(prefix="wetbase-vs-liggghts-")
    inputs = {}
    for name, timed in (("full", args.steps), ("setup", 0)):
        inputs[name] = os.path.join(work, name)
        os.makedirs(inputs[name])
        subprocess.run([sys.executable, os.path.join(HERE, "make_input.py"), args.bed,
                        inputs[name], str(WARMUP), str(timed)], check=True)
    particles = sum(1 for line in open(args.bed) if line.strip() and not line.startswith("#")) - 1
    bench = [args.wetbase, "bench", "--steps", str(args.steps), "--threads", str(args.threads),
             "--json"] + args.bench_args.split()

    def start(command, cwd=None):
        return subprocess.Popen(["taskset", "-c", cpus] + command, cwd=cwd,
                                stdout=subprocess.PIPE if cwd is None else subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, text=True, start_new_session=True)

    print("round,threads,wetbase_1e6_per_cpu_s,liggghts_1e6_per_cpu_s,ratio,wetbase_runs,"
          "liggghts_timed_cpu_s")
    ratios = []
    for r in range(args.rounds):
        setup_cpu = cpu_of(start(liggghts_command(args.threads), cwd=inputs["setup"]))
        lig = start(liggghts_command(args.threads), cwd=inputs["full"])
        wet = start(bench)
        wet_steps = wet_cpu = 0.0
        wet_runs = 0
        running, waiting = lig, wet
        signal_session(wet, signal.SIGSTOP)
        lig_cpu = None
        while True:
            time.sleep(args.slice)
            # Not lig.poll(): that reaps the process and loses its CPU time.
            pid, status, usage = os.wait4(lig.pid, os.WNOHANG)
            if pid != 0:
                lig.returncode = os.waitstatus_to_exitcode(status)
                if lig.returncode != 0:
                    sys.exit(f"interleaved.py: LIGGGHTS exited with {lig.returncode}")
                lig_cpu = usage.ru_utime + usage.ru_stime
                break
            if wet.poll() is not None:  # a finished bench: count it, start the next
                out = json.loads(wet.stdout.read())
                wet_steps += out["steps"] * out["particles"]
                wet_cpu += out["cpu_s"]
                wet_runs += 1
                wet = start(bench)
                signal_session(wet, signal.SIGSTOP)
                running, waiting = lig, wet
            signal_session(running, signal.SIGSTOP)
            signal_session(waiting, signal.SIGCONT)
            running, waiting = waiting, running
        # The bench beside LIGGGHTS' last slices finishes alone; it still counts.
        signal_session(wet, signal.SIGCONT)
        out = json.loads(wet.communicate()[0])
        wet_steps += out["steps"] * out["particles"]
        wet_cpu += out["cpu_s"]
        wet_runs += 1
        timed_cpu = lig_cpu - setup_cpu
        wet_rate = wet_steps / wet_cpu / 1e6
        lig_rate = particles * args.steps / timed_cpu / 1e6
        ratios.append(wet_rate / lig_rate)
        print("%d,%d,%.3f,%.3f,%.3f,%d,%.2f" % (r + 1, args.threads, wet_rate, lig_rate,
                                                 wet_rate / lig_rate, wet_runs, timed_cpu),
              flush=True)
    print("# threads/ranks %d: median ratio per CPU second %.2f over %d rounds" %
          (args.threads, statistics.median(ratios), len(ratios)))


if __name__ == "__main__":
    main()
