#!/usr/bin/env python3
"""Checks of the database commands that take more than one command (tests/CMakeLists.txt).

Usage:
  db_cli.py export-check WETBASE DB SOURCE...   export --sweep all (csv and jsonl) against the
                                                imported files, and --sweep ID of the first one
  db_cli.py roundtrip WETBASE DB DIR            export jsonl, import it into a fresh database,
                                                and compare the two exports
  db_cli.py malformed WETBASE DIR GOOD.jsonl    bad lines are refused with file:line, nothing
                                                is imported, not even from a good file beside
  db_cli.py conflict WETBASE DIR GOOD.json       a file whose line 2 is line 1 with another state
                                                hash is refused whole; the file before it stays
  db_cli.py corrupt SRC DST                     DST: a copy of SRC with a page in the middle
                                                overwritten
  db_cli.py stale-index SRC DST                 DST: a copy of SRC whose results index is
                                                declared on other columns than it holds
  db_cli.py newer SRC DST VERSION               DST: a copy of SRC with user_version = VERSION
Exit 0 when every check holds; each failed check is printed.
"""
import csv
import io
import json
import os
import re
import shutil
import sqlite3
import subprocess
import sys

FAILURES = []


def check(ok, what):
    print(("ok: " if ok else "FAIL: ") + what)
    if not ok:
        FAILURES.append(what)


def run(cmd, want=0):
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != want:
        print(proc.stdout + proc.stderr)
    check(proc.returncode == want, f"exit {want}: {' '.join(cmd[1:])}")
    return proc


def remove_db(path):
    for p in (path, path + "-wal", path + "-shm", path + ".partial"):
        if os.path.lexists(p):
            os.remove(p)


def read_sources(paths):
    """The result objects of the files, in import order, each (test, seed, state_hash) once."""
    seen, out = set(), []
    for p in paths:
        if p.endswith(".json"):
            objects = [json.load(open(p))]
        else:
            objects = [json.loads(l) for l in open(p) if l.strip() and not l.startswith("#")]
        for o in objects:
            key = (o["test"], o["seed"], o["state_hash"])
            if key not in seen:
                seen.add(key)
                out.append(o)
    return out


def same_number(csv_text, value):
    # The export writes the shortest text that reads back as the same double: no tolerance.
    if value is None:
        return csv_text == ""
    return csv_text != "" and float(csv_text) == float(value)


def compare_csv_row(row, src, label):
    pairs = [("deflection_um", "deflection_um"), ("modulus_MPa", "modulus_MPa"),
             ("dpi_mm_per_blow", "dpi_mm_per_blow"), ("friction", "friction"),
             ("tau_kPa", "suction_kPa"), ("solid_fraction", "solid_fraction"),
             ("fill_height_mm", "fill_height_mm"), ("wall_s", "wall_s"),
             ("simulated_s", "simulated_s"), ("time_step_s", "dt_s")]
    bad = [c for c, k in pairs if not same_number(row[c], src.get(k))]
    bad += [c for c in ("test", "state_hash", "engine_version", "moisture_model")
            if row[c] != str(src.get(c))]
    bad += [c for c in ("seed", "threads") if int(row[c]) != src[c]]
    bad += ["status"] if row["status"] != "done" else []
    check(not bad, f"{label}: csv equals the source" + (f" (differs: {bad})" if bad else ""))


def export_check(wetbase, db, sources):
    expected = read_sources(sources)
    by_key = {(o["test"], o["seed"], o["state_hash"]): o for o in expected}
    out = run([wetbase, "export", "--db", db, "--sweep", "all", "--format", "csv"]).stdout
    rows = list(csv.DictReader(io.StringIO(out)))
    check(len(rows) == len(expected),
          f"csv: {len(rows)} rows, one per distinct result of the sources ({len(expected)})")
    for row in rows:
        src = by_key.get((row["test"], int(row["seed"]), row["state_hash"]))
        check(src is not None, f"run {row['run_id']} comes from a source")
        if src is not None:
            compare_csv_row(row, src, f"run {row['run_id']}")
    lines = run([wetbase, "export", "--db", db, "--sweep", "all", "--format", "jsonl"]).stdout
    objects = [json.loads(l) for l in lines.splitlines()]
    check(len(objects) == len(expected), f"jsonl: {len(objects)} lines")
    check(all(o["result"] == by_key[(o["run"]["test"], o["run"]["seed"], o["run"]["state_hash"])]
              for o in objects), "jsonl: every result object equals its source object")
    # The first file alone, through its sweep id from `sweep list`.
    listing = run([wetbase, "sweep", "list", "--db", db]).stdout
    name = os.path.basename(sources[0])
    match = re.search(r"^(\d+) .*\"file\":\"[^\"]*/" + re.escape(name) + "\"", listing, re.M)
    check(match is not None, f"sweep list names {name}")
    if match:
        first = read_sources(sources[:1])
        out = run([wetbase, "export", "--db", db, "--sweep", match.group(1)]).stdout
        rows = list(csv.DictReader(io.StringIO(out)))
        check(len(rows) == len(first), f"--sweep {match.group(1)}: {len(rows)} rows = lines of {name}")
        for row, src in zip(rows, first):
            compare_csv_row(row, src, f"{name} in line order, run {row['run_id']}")


def roundtrip(wetbase, db, folder):
    dump, copy = os.path.join(folder, "roundtrip.jsonl"), os.path.join(folder, "roundtrip.db")
    remove_db(copy)
    with open(dump, "w") as f:
        f.write(run([wetbase, "export", "--db", db, "--sweep", "all", "--format", "jsonl"]).stdout)
    run([wetbase, "import", "--db", copy, dump])

    def rows(path):
        out = run([wetbase, "export", "--db", path, "--sweep", "all"]).stdout
        return [{k: v for k, v in r.items() if k not in ("run_id", "sweep_id")}
                for r in csv.DictReader(io.StringIO(out))]
    a, b = rows(db), rows(copy)
    check(len(a) > 0 and a == b,
          f"an export imported into a fresh database exports the same {len(a)} rows "
          "(procedure and state hashes included)")
    listings = [run([wetbase, "sweep", "list", "--db", p]).stdout for p in (db, copy)]
    check(listings[0] == listings[1], "and the same sweeps (ids, counts, definitions)")
    again = run([wetbase, "import", "--db", copy, dump]).stdout
    check(re.search(r"imported 0 of \d+ results", again) is not None, "importing it again adds 0")


def malformed(wetbase, folder, good):
    bad_file, db = os.path.join(folder, "malformed.jsonl"), os.path.join(folder, "malformed.db")
    remove_db(db)
    first = next(l for l in open(good) if l.strip() and not l.startswith("#"))
    no_hash = json.loads(first)
    del no_hash["state_hash"]
    with open(bad_file, "w") as f:
        f.write(first)                                          # 1: a good result
        f.write("# a comment line is skipped\n")                # 2
        f.write(first[: len(first) // 2] + "\n")                # 3: cut in the middle
        f.write(json.dumps(no_hash) + "\n")                     # 4: no state hash
        f.write(first.replace('"test":"lwd"', '"test":"cbr"'))  # 5: an unknown test
    proc = run([wetbase, "import", "--db", db, good, bad_file], want=2)
    err = proc.stderr
    print(err, end="")
    check(re.search(r"malformed\.jsonl:3: malformed JSON", err) is not None, "line 3: malformed JSON")
    check(re.search(r"malformed\.jsonl:4: \"state_hash\" must be 16 hex digits", err) is not None,
          "line 4: no state hash")
    check(re.search(r"malformed\.jsonl:5: \"test\" must be \"lwd\" or \"dcp\"", err) is not None,
          "line 5: unknown test")
    check(re.search(r"malformed\.jsonl:[12]:", err) is None, "lines 1 and 2 are not blamed")
    check("3 malformed; nothing was imported" in err, "the summary says nothing was imported")
    check(not os.path.exists(db), "no database was written, not even from the good file")


def conflict(wetbase, folder, good):
    bad_file, db = os.path.join(folder, "conflict.jsonl"), os.path.join(folder, "conflict.db")
    remove_db(db)
    line = json.load(open(good))
    other = dict(line, state_hash="0123456789abcdef")
    with open(bad_file, "w") as f:
        f.write(json.dumps(dict(line, state_hash="fedcba9876543210")) + "\n")
        f.write(json.dumps(other) + "\n")
    proc = run([wetbase, "import", "--db", db, good, bad_file], want=2)
    print(proc.stdout + proc.stderr, end="")
    check(re.search(r"conflict\.jsonl:2: sweep \d+ has run \d+ of the same test, procedure and "
                    r"seed with another state hash", proc.stderr) is not None,
          "line 2 is named as the conflict")
    check("nothing of " + bad_file + " was imported" in proc.stderr, "the file is named as refused")
    out = run([wetbase, "export", "--db", db, "--sweep", "all"]).stdout
    hashes = [r["state_hash"] for r in csv.DictReader(io.StringIO(out))]
    check(hashes == [line["state_hash"]],
          f"only the file before it was imported (state hashes {hashes}): line 1 rolled back")


def corrupt(src, dst):
    remove_db(dst)  # a stale -wal beside it would be replayed into the copy
    shutil.copyfile(src, dst)
    with open(dst, "r+b") as f:
        header = f.read(100)
        page = int.from_bytes(header[16:18], "big") or 65536
        size = os.path.getsize(dst)
        middle = (size // 2) // page * page
        f.seek(middle)
        f.write(bytes([0xA5]) * page)
    print(f"{dst}: page at byte {middle} of {size} overwritten ({page} bytes of 0xA5)")


def stale_index(src, dst):
    """Sound pages, inconsistent contents: integrity_check answers with rows, not an error."""
    remove_db(dst)  # a stale -wal beside it would be replayed into the copy
    shutil.copyfile(src, dst)
    con = sqlite3.connect(dst)
    con.execute("PRAGMA writable_schema = ON")
    con.execute("UPDATE sqlite_master SET sql = 'CREATE INDEX results_tau_friction ON results "
                "(friction, tau_kPa)' WHERE name = 'results_tau_friction'")
    con.commit()
    con.close()
    print(f"{dst}: results_tau_friction declared on (friction, tau_kPa), built on (tau_kPa, friction)")


def newer(src, dst, version):
    remove_db(dst)  # a stale -wal beside it would be replayed into the copy
    shutil.copyfile(src, dst)
    con = sqlite3.connect(dst)
    con.execute(f"PRAGMA user_version = {int(version)}")
    con.commit()
    con.close()
    print(f"{dst}: user_version {version}")


def main(argv):
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    mode, args = argv[0], argv[1:]
    if mode == "export-check":
        export_check(args[0], args[1], args[2:])
    elif mode == "roundtrip":
        roundtrip(*args)
    elif mode == "malformed":
        malformed(*args)
    elif mode == "conflict":
        conflict(*args)
    elif mode == "corrupt":
        corrupt(*args)
    elif mode == "stale-index":
        stale_index(*args)
    elif mode == "newer":
        newer(*args)
    else:
        print(__doc__, file=sys.stderr)
        return 2
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
