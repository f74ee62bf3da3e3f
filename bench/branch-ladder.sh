#!/usr/bin/env bash
# More load cycles (LWD) or blows (DCP) of a finished run at each of several steps, one after
# another on 1 thread (docs/accuracy.md, "Branched cycles and blows").
# Usage: bench/branch-ladder.sh [--cycles K] [--settle-factor F] RUN_DIR OUT_DIR TAG DT...
# Branches go to OUT_DIR/TAG-dtDT, each with its result.json; the options go to
# bench/branch_run.py. Then bench/branch_traces.py OUT_DIR/TAG-dtBASE OUT_DIR/TAG-dt...
set -euo pipefail
cd "$(dirname "$0")/.."
usage="usage: bench/branch-ladder.sh [--cycles K] [--settle-factor F] RUN_DIR OUT_DIR TAG DT..."
options=()
while [ $# -gt 0 ] && [ "${1#--}" != "$1" ]; do
  [ $# -ge 2 ] || { echo "$usage" >&2; exit 2; }
  options+=("$1" "$2")
  shift 2
done
run=${1:?$usage}
out=${2:?$usage} tag=${3:?$usage}
shift 3
[ $# -gt 0 ] || { echo "$usage" >&2; exit 2; }
wetbase=${WETBASE:-build/service/wetbase}
test=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["procedure"]["test"])' "$run/procedure.json")
for dt in "$@"; do
  branch="$out/$tag-dt$dt"
  python3 bench/branch_run.py "$run" "$branch" "$dt" "${options[@]}"
  "$wetbase" "$test" --resume "$branch" --threads 1 --json >"$branch.json" 2>"$branch.log"
  python3 - "$run/progress.json" "$branch.json" <<'PY'
import json, sys
done = json.load(open(sys.argv[1]))
r = json.load(open(sys.argv[2]))
if "peak_deflections_um" in r:
    new = r["peak_deflections_um"][len(done["peak_deflections_m"]):]
    print(sys.argv[2], "Delta of the new cycles", ", ".join("%.2f um" % d for d in new))
else:
    new = r["penetrations_mm"][len(done["penetrations_m"]):]
    print(sys.argv[2], "penetration of the new blows", ", ".join("%.3f mm" % p for p in new))
PY
done
