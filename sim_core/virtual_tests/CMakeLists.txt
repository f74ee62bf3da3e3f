# The report's virtual LWD and DCP tests on the engine: specimen generation, the procedures and
# presets, settle and measure, the bench scenes, VTK frames. Links the engine, never the reverse.
add_library(wetbase_virtual_tests
  accuracy_study.cpp
  bench_run.cpp
  generate.cpp
  named_scenes.cpp
  procedures.cpp
  vtk.cpp
)
target_link_libraries(wetbase_virtual_tests PUBLIC wetbase_sim_core PRIVATE wetbase_warnings)
# The same floating-point rules as the engine: a procedure's measurements (settled heights,
# peak deflections) are part of the results that must be bit-identical on every machine.
target_compile_options(wetbase_virtual_tests PRIVATE -fno-math-errno -ffp-contract=off)
