#!/usr/bin/env bash
# ThreadSanitizer run of the multi-threaded tests. The engine's threads are std::threads that
# meet through C++ atomics (sim_core/thread_team.hpp), which TSan sees, so GCC's own TSan
# serves (until 2026-12-25 the engine used OpenMP, whose GCC runtime TSan cannot see: this
# script then needed clang with LLVM's libomp and Archer).
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${WETBASE_BUILD_DIR:-build-tsan}
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DWETBASE_SANITIZE=thread \
  -DWETBASE_WERROR=OFF >/dev/null
cmake --build "$dir" -j "$(nproc)" --target wetbase_tests >/dev/null
TSAN_OPTIONS="halt_on_error=1" "$dir/tests/wetbase_tests" "[determinism],[thread-team]"
