#!/usr/bin/env python3
"""`wetbase fit` on tests/cli/synthetic-sweep.jsonl recovers the coefficients the file was made from.

Usage: fit_synthetic.py EXE SWEEP.jsonl OUT_FIT.json

The sweep's 48 suction records are the report's eq 24 (LWD deflection, um:
340 + 3.25 / mu^2 + 49.8 ln(1/tau)) and eq 31 (DCP, mm/blow: 12.4 + (10.6 / tau) / mu^2 +
1.36 ln(1/tau)) at the Table 5 grid (4 suctions x 3 frictions, 2 seeds) plus noise, the same
truths as tests/calib/test_dem_fit.cpp; the 49th record is a dry run, which the fit skips. (The
file's generator is not in the repository; the records scatter about these surfaces with an rms
of 3.2 um and 0.27 mm/blow and a mean of -0.4 um and -0.01 mm/blow, as Gaussian noise of sigma
about 3 um and 0.3 mm/blow would.)
The fit written to OUT_FIT.json (removed first, so a stale one is never read: CTest fixture
synthetic_fit) must give each of the report form's coefficients within 3 of its standard errors
of the truth (99.7 % for Gaussian noise); each standard error must be below the coefficient's
size (the data determine it) and above zero.
"""
import json
import math
import os
import re
import subprocess
import sys

TRUTH = {
    "lwd": ("eq24", "deflection_um", [340.0, 3.25, 49.8],
            lambda c, tau, mu: c[0] + c[1] / mu**2 + c[2] * math.log(1 / tau)),
    "dcp": ("eq31", "dpi_mm_per_blow", [12.4, 10.6, 1.36],
            lambda c, tau, mu: c[0] + (c[1] / tau) / mu**2 + c[2] * math.log(1 / tau)),
}


def fail(message):
    print(f"FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def main(exe, sweep, out_path):
    if os.path.exists(out_path):
        os.remove(out_path)
    proc = subprocess.run([exe, "fit", "--results", sweep, "--out", out_path],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    out = proc.stdout.decode()
    print(out, end="")
    if proc.returncode != 0:
        fail(f"exit status {proc.returncode}, expected 0")
    if not re.search(r"fit-[0-9a-f]+ from 48 records \(1 skipped\)", out):
        fail("the summary does not say 48 records (1 skipped)")
    fit = json.load(open(out_path))
    if fit["provenance"]["records_used"] != 48 or fit["provenance"]["records_skipped"] != 1:
        fail(f"provenance {fit['provenance']}")
    for test, (form_tag, _, truth, _) in TRUTH.items():
        forms = [f for f in fit[test]["forms_compared"] if form_tag in f["form"].replace(" ", "")]
        if len(forms) != 1:
            fail(f"{test}: no single report form among {[f['form'] for f in fit[test]['forms_compared']]}")
        f = forms[0]
        if f["records"] != 24:
            fail(f"{test}: {f['records']} records, expected 24")
        for term, c, se, t in zip(f["terms"], f["coefficients"], f["standard_errors"], truth):
            print(f"{test} {term}: fitted {c:.6g} +/- {se:.3g}, truth {t}, "
                  f"{abs(c - t) / se if se > 0 else float('inf'):.2f} standard errors")
            if not 0 < se < abs(t):
                fail(f"{test} {term}: standard error {se} not in (0, {abs(t)})")
            if abs(c - t) >= 3 * se:
                fail(f"{test} {term}: {c} is {abs(c - t) / se:.2f} standard errors from {t}")
    print("ok: both report forms recover the sweep's coefficients within 3 standard errors")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
