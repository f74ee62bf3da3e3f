#!/usr/bin/env bash
# The state hashes that show a refactor left the behaviour unchanged: the bench scenes (dense
# bed, lwd-cycle, dcp-blow) and the quick LWD and DCP presets, dry and with the suction law,
# each on 1 and 2 threads. Run it with the binary before and after the change and compare the
# two outputs (diff): any line that differs is a change of the arithmetic.
# Usage: bench/state-hashes.sh [BINARY=build/service/wetbase] [STEPS=2000]
#   env CACHE=DIR: the specimen and bed cache (default: a fresh one, so that the binary under
#   test builds every specimen and bed itself).
set -euo pipefail
cd "$(dirname "$0")/.."
exe=${1:-build/service/wetbase}
steps=${2:-2000}
cache=${CACHE:-$(mktemp -d)}

hash_of() {  # hash_of COMMAND... -> the state_hash of its --json result
  "$@" --json --cache-dir "$cache" | python3 -c "import json,sys; print(json.load(sys.stdin)['state_hash'])"
}

for threads in 1 2; do
  for scene in dense-bed lwd-cycle dcp-blow; do
    echo "bench $scene threads=$threads steps=$steps: $(hash_of "$exe" bench --scene "$scene" --steps "$steps" --threads "$threads")"
  done
  for test in lwd dcp; do
    echo "$test quick dry threads=$threads: $(hash_of "$exe" "$test" --preset quick --threads "$threads")"
    echo "$test quick suction 114 kPa mu 0.2 threads=$threads: $(hash_of "$exe" "$test" --preset quick --threads "$threads" --moisture-model suction --suction-kPa 114 --friction 0.2)"
  done
done
