#!/usr/bin/env bash
# Configures and builds wetbase into ./build (Release, warnings as errors).
# Extra arguments go to cmake's configure step, e.g. -DWETBASE_SANITIZE=address,undefined.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${WETBASE_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE:-Release} "$@"
cmake --build "$build_dir" -j "$(nproc)"
