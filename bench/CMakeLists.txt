# Benchmarks run through `wetbase bench` (service/cmd_bench.cpp) on the named scenes of
# sim_core/virtual_tests/named_scenes.hpp; scripts and committed results live here.

# The machine's cost of passing data between two CPUs (docs/performance.md).
find_package(Threads REQUIRED)
add_executable(wetbase_cross_core cross_core.cpp)
target_link_libraries(wetbase_cross_core PRIVATE Threads::Threads wetbase_warnings)
