#!/usr/bin/env python3
"""`wetbase bench` on the small cached bed, with every promise checked from its JSON.

Usage:
  bench_small.py setup EXE CACHE_DIR OUT.json
      Removes CACHE_DIR and OUT.json, settles the small bed into CACHE_DIR and times the dense
      bed on it (exit 0, huge pages on, a throughput and a state hash); writes the JSON to
      OUT.json for the tests that need the bed (CTest fixture bench_bed).
  bench_small.py no-huge-pages EXE CACHE_DIR REFERENCE.json
      The same command with WETBASE_HUGE_PAGES=0 and a bed settled afresh in its own CACHE_DIR:
      huge pages off, and the same state hash as REFERENCE.json (the page size changes where the
      arrays lie, never a bit of the state).
  bench_small.py corrupt-cache EXE CACHE_DIR SOURCE_CACHE_DIR REFERENCE.json
      SOURCE_CACHE_DIR copied to CACHE_DIR with a byte of its bed flipped: the bed is refused with
      a message, settled again, and gives REFERENCE.json's state hash.
  bench_small.py instrument EXE CACHE_DIR SCENE
      The plate's load cycle (lwd-cycle) or the cone's blow (dcp-blow) on the cached bed: the
      bed comes from the cache, and the body moves down in the timed steps.
"""
import json
import os
import re
import shutil
import subprocess
import sys

BENCH = ["bench", "--particles", "300", "--threads", "1", "--json", "--settle-cap", "0.02"]


def fail(message):
    print(f"FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def bench(exe, cache, extra, env=None):
    command = [exe] + BENCH + ["--cache-dir", cache] + extra
    print("+", " ".join(command), flush=True)
    proc = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    sys.stderr.write(proc.stderr.decode("utf-8", "replace"))
    out = proc.stdout.decode("utf-8", "replace")
    print(out, end="")
    if proc.returncode != 0:
        fail(f"exit status {proc.returncode}, expected 0")
    lines = [l for l in out.splitlines() if l.startswith("{")]
    if len(lines) != 1:
        fail(f"expected one JSON line, got {len(lines)}")
    return json.loads(lines[0])


def expect(what, ok):
    if not ok:
        fail(what)
    print(f"ok: {what}")


def main(argv):
    mode, exe, cache = argv[0], argv[1], argv[2]
    if mode == "setup":
        out_path = argv[3]
        shutil.rmtree(cache, ignore_errors=True)
        if os.path.exists(out_path):
            os.remove(out_path)
        r = bench(exe, cache, ["--steps", "200"])
        expect("huge pages on by default", r.get("huge_pages") is True)
        expect("a positive throughput", r.get("particle_steps_per_s", 0) > 0)
        expect("a state hash", re.fullmatch(r"[0-9a-f]{16}", str(r.get("state_hash"))) is not None)
        expect("the bed was settled here, not taken from an old cache", r.get("bed_from_cache") is False)
        with open(out_path, "w") as f:
            json.dump(r, f)
    elif mode == "no-huge-pages":
        with open(argv[3]) as f:
            reference = json.load(f)
        shutil.rmtree(cache, ignore_errors=True)
        env = dict(os.environ, WETBASE_HUGE_PAGES="0")
        r = bench(exe, cache, ["--steps", "200"], env)
        expect("huge pages off with WETBASE_HUGE_PAGES=0", r.get("huge_pages") is False)
        expect("the bed was settled here", r.get("bed_from_cache") is False)
        expect(f"the same state hash as with huge pages ({r.get('state_hash')} vs "
               f"{reference.get('state_hash')})", r.get("state_hash") == reference.get("state_hash"))
    elif mode == "instrument":
        scene = argv[3]
        r = bench(exe, cache, ["--steps", "1000", "--scene", scene])
        expect(f"scene {scene}", r.get("scene") == scene)
        expect("the bed from bench_small's cache", r.get("bed_from_cache") is True)
        d = r.get("body_displacement_mm")
        # The body starts at rest on the bed's highest particle and is loaded downward (its weight
        # and the pulse) in the timed steps, so it must move down: a displacement of 0 (a body
        # that never moves) or an upward one fails.
        expect(f"the body moved down ({d} mm > 0)", isinstance(d, (int, float)) and d > 0)
        expect("a load at the end", isinstance(r.get("body_load_kN"), (int, float)))
    elif mode == "corrupt-cache":
        # A copy of bench_bed's cache with one byte of the settled bed flipped: the bed is refused,
        # said so, and settled again to the same state as the reference's.
        source, reference_path = argv[3], argv[4]
        with open(reference_path) as f:
            reference = json.load(f)
        shutil.rmtree(cache, ignore_errors=True)
        shutil.copytree(source, cache)
        beds = [n for n in os.listdir(cache) if n.endswith(".ckpt")]
        expect(f"one cached bed to damage ({beds})", len(beds) == 1)
        path = os.path.join(cache, beds[0])
        data = bytearray(open(path, "rb").read())
        data[len(data) // 2] ^= 0x5A
        open(path, "wb").write(data)
        command = [exe] + BENCH + ["--cache-dir", cache, "--steps", "200"]
        proc = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        err = proc.stderr.decode("utf-8", "replace")
        sys.stderr.write(err)
        if proc.returncode != 0:
            fail(f"exit status {proc.returncode}, expected 0")
        r = json.loads(proc.stdout.decode())
        expect("the damaged bed refused, and said so",
               re.search(r"cached bed refused, rebuilding: .*checksum mismatch", err) is not None)
        expect("the bed settled again", r.get("bed_from_cache") is False)
        expect(f"the same state hash as from the undamaged bed ({r.get('state_hash')})",
               r.get("state_hash") == reference.get("state_hash"))
    else:
        fail(f"unknown mode {mode}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
