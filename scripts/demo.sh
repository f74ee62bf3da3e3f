#!/usr/bin/env bash
# README command (1): install what is missing, build, run the main job (the settling demo).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
exec "${WETBASE_BUILD_DIR:-build}/service/wetbase" demo "$@"
