#!/usr/bin/env bash
# ThreadSanitizer run of the multi-threaded tests. GCC's libgomp is not instrumented, so TSan
# cannot see its barriers and reports false races; this build uses clang with LLVM's libomp
# and its TSan tool (Archer), which can. Needs: clang, libomp-14-dev (Debian).
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${WETBASE_BUILD_DIR:-build-tsan}
CXX=clang++ cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DWETBASE_SANITIZE=thread \
  -DWETBASE_WERROR=OFF >/dev/null
cmake --build "$dir" -j "$(nproc)" --target wetbase_tests >/dev/null
archer=$(ls /usr/lib/llvm-*/lib/libarcher.so | head -n 1)
OMP_TOOL_LIBRARIES="$archer" TSAN_OPTIONS="halt_on_error=1" \
  "$dir/tests/wetbase_tests" "[determinism]"
