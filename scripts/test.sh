#!/usr/bin/env bash
# README command (2): install what is missing, build, run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh "$@"
ctest --test-dir "${WETBASE_BUILD_DIR:-build}" --output-on-failure -j "$(nproc)"
