#!/usr/bin/env python3
"""Compares two wetbase binaries' bench throughput on a machine whose speed drifts.

Usage: ab_interleaved.py BINARY_A BINARY_B [--steps N] [--threads T] [--rounds R]
                         [--slice S] [--bench-args "..."]

On a shared VM the speed of a core changes by 15-40 % from one run to the next, and two runs
side by side on two cores drift apart as much (docs/decisions.md#interleaved-ab), so
alternating whole runs cannot resolve a change of a few per cent. Here both benches run at once
on the same core(s) and take turns: one is stopped (SIGSTOP) while the other runs for a slice
of S seconds (0.05 by default), so both see the same machine at the same moments. Each reports
its timed steps per CPU second (`particle_steps_per_cpu_s`: the CPU time excludes the slices it
was stopped). The rounds alternate which binary starts. One thread runs on CPU 1, more threads
on all CPUs.

Prints each round's figures (1e6 particle-steps per CPU second), B / A and both state hashes,
then the median of B / A. Binaries that compute the same thing must print the same hash.
Two copies of one binary gave medians 1.000 and 1.001, single rounds 0.98-1.02, on the
2-core AMD EPYC VM (bench/journal/measuring.md).
"""
import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import time


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("binary_a")
    parser.add_argument("binary_b")
    parser.add_argument("--steps", type=int, default=1500)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--rounds", type=int, default=10)
    parser.add_argument("--slice", type=float, default=0.05, help="seconds each runs in turn")
    parser.add_argument("--bench-args", default="", help="more arguments for `wetbase bench`")
    args = parser.parse_args()
    if args.steps < 1 or args.threads < 1 or args.rounds < 1 or not args.slice > 0:
        sys.exit("ab_interleaved.py: --steps, --threads and --rounds must be >= 1, --slice > 0")
    cpus = "1" if args.threads == 1 and (os.cpu_count() or 1) > 1 else f"0-{(os.cpu_count() or 1) - 1}"
    binaries = (args.binary_a, args.binary_b)
    command = ["bench", "--steps", str(args.steps), "--threads", str(args.threads), "--json"]
    command += args.bench_args.split()
    ratios = []
    differing = 0
    print("# A %s\n# B %s\n# %s, taking turns every %g s on CPU %s" %
          (binaries[0], binaries[1], " ".join(command), args.slice, cpus))
    print("round,A_1e6_per_cpu_s,B_1e6_per_cpu_s,B_over_A,hash_A,hash_B")
    for r in range(args.rounds):
        order = (0, 1) if r % 2 == 0 else (1, 0)
        procs = {}
        for which in order:
            procs[which] = subprocess.Popen(["taskset", "-c", cpus, binaries[which]] + command,
                                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                            text=True)
        running, waiting = order
        os.kill(procs[waiting].pid, signal.SIGSTOP)
        while any(p.poll() is None for p in procs.values()):
            time.sleep(args.slice)
            if procs[waiting].poll() is None:
                if procs[running].poll() is None:
                    os.kill(procs[running].pid, signal.SIGSTOP)
                os.kill(procs[waiting].pid, signal.SIGCONT)
                running, waiting = waiting, running
            elif procs[running].poll() is None:
                os.kill(procs[running].pid, signal.SIGCONT)
        results = {}
        for which, p in procs.items():
            out = p.stdout.read()
            if p.returncode != 0:
                sys.exit(f"ab_interleaved.py: {binaries[which]} bench failed ({p.returncode})")
            results[which] = json.loads(out)
        a = results[0]["particle_steps_per_cpu_s"] / 1e6
        b = results[1]["particle_steps_per_cpu_s"] / 1e6
        ratios.append(b / a)
        print("%d,%.3f,%.3f,%.4f,%s,%s" % (r + 1, a, b, b / a, results[0]["state_hash"],
                                           results[1]["state_hash"]), flush=True)
        if results[0]["state_hash"] != results[1]["state_hash"]:
            differing += 1
    print("# median B/A %.4f over %d rounds, %d above 1" %
          (statistics.median(ratios), len(ratios), sum(x > 1 for x in ratios)))
    if differing:
        print("# the state hashes differ in %d rounds: the binaries do not compute the same" %
              differing)


if __name__ == "__main__":
    main()
