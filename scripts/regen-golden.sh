#!/usr/bin/env bash
# Regenerates the golden force files of tests/sim_core/golden/ (README.md there) from the
# committed configuration, and says which law's file moved and by how much.
#   scripts/regen-golden.sh                  rewrite dry.txt, exponential.txt, suction.txt and
#                                            liquid_bridge.txt; print each law's differences
#   scripts/regen-golden.sh --check          change nothing; exit 1 when a law moved beyond
#                                            the tolerance
#   scripts/regen-golden.sh --configuration  also make a new configuration.txt (then every file
#                                            changes; the differences printed are meaningless)
#   scripts/regen-golden.sh --sensitivity    print how far the values move for a one-ulp change
#                                            of every position and for each law's coefficient
# Builds wetbase_golden_gen in ${WETBASE_BUILD_DIR:-build} (configured if absent).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-write}
case "$mode" in
  write | --check | --configuration | --sensitivity) ;;
  *)
    sed -n '2,12p' "$0" >&2
    exit 2
    ;;
esac
build_dir=${WETBASE_BUILD_DIR:-build}
golden=tests/sim_core/golden
[[ -f "$build_dir/CMakeCache.txt" ]] || cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build_dir" -j 2 --target wetbase_golden_gen >/dev/null
gen="$build_dir/tests/wetbase_golden_gen"

if [[ "$mode" == --sensitivity ]]; then
  exec "$gen" sensitivity "$golden/configuration.txt"
fi

new=$(mktemp -d)
trap 'rm -rf "$new"' EXIT
if [[ "$mode" == --configuration ]]; then
  "$gen" configuration "$new/configuration.txt"
else
  cp "$golden/configuration.txt" "$new/configuration.txt"
fi
"$gen" forces "$new/configuration.txt" "$new" >/dev/null

echo "# each law against the committed files (tolerance: golden.hpp kRelativeTolerance)"
status=0
"$gen" compare "$golden" "$new" || status=$?
if [[ $status -gt 1 ]]; then
  exit "$status"
fi
if [[ "$mode" == --check ]]; then
  exit "$status"
fi
changed=0
for f in "$new"/*.txt; do
  name=$(basename "$f")
  if ! cmp -s "$f" "$golden/$name"; then
    cp "$f" "$golden/$name"
    echo "rewrote $golden/$name"
    changed=1
  fi
done
[[ $changed == 1 ]] || echo "no file changed"
