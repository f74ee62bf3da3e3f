#!/usr/bin/env bash
# One more load cycle (LWD) or blow (DCP) of a finished run at each of several steps, one after
# another on 1 thread (docs/accuracy.md, "The report LWD's step error on one load cycle").
# Usage: bench/branch-ladder.sh RUN_DIR OUT_DIR TAG DT... ; branches go to OUT_DIR/TAG-dtDT,
# each with its result.json; then bench/branch_traces.py OUT_DIR/TAG-dtBASE OUT_DIR/TAG-dt...
set -euo pipefail
cd "$(dirname "$0")/.."
run=${1:?usage: bench/branch-ladder.sh RUN_DIR OUT_DIR TAG DT...}
out=${2:?usage} tag=${3:?usage}
shift 3
wetbase=${WETBASE:-build/service/wetbase}
test=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["procedure"]["test"])' "$run/procedure.json")
for dt in "$@"; do
  branch="$out/$tag-dt$dt"
  python3 bench/branch_run.py "$run" "$branch" "$dt"
  "$wetbase" "$test" --resume "$branch" --threads 1 --json >"$branch.json" 2>"$branch.log"
  python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); print(sys.argv[1], "Delta of the cycle %.2f um" % r["peak_deflections_um"][-1] if "peak_deflections_um" in r else "penetration of the blow %.3f mm" % r["penetrations_mm"][-1])' "$branch.json"
done
