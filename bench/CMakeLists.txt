# Benchmarks run through `wetbase bench` (service/cmd_bench.cpp) on the named scenes of
# sim_core/named_scenes.hpp; scripts and committed results live here.
