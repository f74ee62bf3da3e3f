#!/usr/bin/env python3
"""Run a command and assert both its exit status and its output.

Usage: expect.py EXIT_CODE REGEX [--not REGEX] [--clean PATH]... -- COMMAND [ARGS...]

CTest's PASS_REGULAR_EXPRESSION ignores the exit status and WILL_FAIL accepts any non-zero one,
so neither tests "exit 2 with a message naming the field". This wrapper passes only when the
command exits with EXIT_CODE and its stdout and stderr together match REGEX (Python syntax,
searched, `.` matching newlines); with --not, also only when that second REGEX does not match.
--clean removes PATH (a cache or output folder) before the command runs.
It prints the command's output and, on a failure, what was expected.
"""
import os
import re
import shutil
import subprocess
import sys


USAGE = "usage: expect.py EXIT_CODE REGEX [--not REGEX] [--clean PATH]... -- COMMAND [ARGS...]"


def main(argv):
    if "--" not in argv:
        print(USAGE, file=sys.stderr)
        return 2
    sep = argv.index("--")
    spec, command = argv[:sep], argv[sep + 1:]
    if len(spec) < 2 or len(spec) % 2 != 0 or not command:
        print(USAGE, file=sys.stderr)
        return 2
    want_code, pattern = int(spec[0]), spec[1]
    forbidden = None
    for option, value in zip(spec[2::2], spec[3::2]):
        if option == "--not":
            forbidden = value
        elif option == "--clean":
            # A cache or output folder of an earlier run would make the result depend on the
            # machine's history (a specimen dropped by older code, say): removed first.
            shutil.rmtree(value, ignore_errors=True)
            if os.path.lexists(value):
                os.remove(value)
        else:
            print(USAGE, file=sys.stderr)
            return 2
    proc = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    output = proc.stdout.decode("utf-8", "replace")
    sys.stdout.write(output)
    if output and not output.endswith("\n"):
        sys.stdout.write("\n")
    failures = []
    if proc.returncode != want_code:
        failures.append(f"exit status {proc.returncode}, expected {want_code}")
    if not re.search(pattern, output, re.DOTALL):
        failures.append(f"output does not match /{pattern}/")
    if forbidden is not None and re.search(forbidden, output, re.DOTALL):
        failures.append(f"output matches the forbidden /{forbidden}/")
    for f in failures:
        print(f"expect.py: FAIL: {f}", file=sys.stderr)
    if not failures:
        print(f"expect.py: ok: exit {want_code}, output matches /{pattern}/")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
