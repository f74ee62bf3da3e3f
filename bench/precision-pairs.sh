#!/usr/bin/env bash
# Is single precision (contact_precision "single") a perturbation of round-off size? For seeds
# 1..N of one preset and test, three runs each from its own fresh specimen cache: double (the
# preset), single, and the floor pair, double at a step a part in a million longer, whose
# difference from double is the protocol's own chaotic amplification of round-off
# (docs/accuracy.md). Results, one JSON object per line with "variant", go to
# bench/results/precision/PRESET-TEST.jsonl; bench/precision_pairs.py summarises them.
# Usage: bench/precision-pairs.sh PRESET lwd|dcp [N=8] [JOBS=2] [build dir]
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/common.sh
preset=$1 test=$2 seeds=${3:-8} jobs=${4:-2}
exe="$(pwd)/${5:-build}/service/wetbase"
work=$(mktemp -d /tmp/wetbase-precision.XXXXXX)
out=bench/results/precision/$preset-$test.jsonl
mkdir -p "$(dirname "$out")"
# The report presets fix the step at 1 us; the others take the automatic step.
if [ "$preset" = report ]; then longer='"time_step_s": 1.000001e-6'; else longer='"time_step_safety": 1.000001'; fi
echo "{\"procedure\": {\"preset\": \"$preset\"}}" > "$work/double.json"
echo "{\"procedure\": {\"preset\": \"$preset\"}, \"contact_precision\": \"single\"}" > "$work/single.json"
echo "{\"procedure\": {\"preset\": \"$preset\"}, $longer}" > "$work/floor.json"
for seed in $(seq 1 "$seeds"); do
  for variant in double single floor; do echo "$seed $variant"; done
done | xargs -P "$jobs" -L 1 sh -c '
  "$0" '"$test"' --scene "'"$work"'/$2.json" --seed "$1" --threads 1 --cache-dir "'"$work"'/cache-$1-$2" --json \
    > "'"$work"'/$1-$2.json" 2> "'"$work"'/$1-$2.log"' "$exe"
echo "# $(machine_description); $(git rev-parse --short HEAD 2>/dev/null || echo unknown); bench/precision-pairs.sh $preset $test $seeds $jobs; 1 thread per run, $jobs runs at a time" > "$out"
for seed in $(seq 1 "$seeds"); do
  for variant in double single floor; do
    python3 -c 'import json, sys; r = json.load(open(sys.argv[1])); r["variant"] = sys.argv[2]; print(json.dumps(r, sort_keys=True))' \
      "$work/$seed-$variant.json" "$variant" >> "$out"
  done
done
rm -rf "$work"
python3 bench/precision_pairs.py "$out"
