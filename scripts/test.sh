#!/usr/bin/env bash
# README command (2): install what is missing, build, run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh "$@"
# ctest runs $(nproc) tests at once. Threads that spin while another test holds the other core
# turned a 10 s test into an hour under OpenMP (CI stop 9 timed out this way), so tests run
# single-threaded except the 1-vs-2-thread determinism checks, the engine's thread team
# (sim_core/thread_team.hpp) yields its core after 50 us of spinning and sleeps after 2 ms, and
# any test that still runs away fails at the timeout instead of eating CI's 90 minutes.
echo "test.sh: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
ctest --test-dir "${WETBASE_BUILD_DIR:-build}" --output-on-failure -j "$(nproc)" --timeout 900
