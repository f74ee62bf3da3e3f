# The report's virtual LWD and DCP tests on the engine: specimen generation, the procedures and
# their phases, the presets, the specimen cache, the run-directory format, settle and measure,
# the bench scenes, VTK frames. Links the engine, never the reverse. JSON (nlohmann) only for
# the run directory's progress.json; the engine stays free of it.
add_library(wetbase_virtual_tests
  accuracy_study.cpp
  bench_run.cpp
  generate.cpp
  moisture_law.cpp
  names.cpp
  named_scenes.cpp
  phase_runner.cpp
  preset_figures.cpp
  presets.cpp
  procedure_phases.cpp
  procedures.cpp
  run_directory.cpp
  specimen_cache.cpp
  vtk.cpp
)
target_link_libraries(wetbase_virtual_tests
  PUBLIC wetbase_sim_core nlohmann_json::nlohmann_json
  PRIVATE wetbase_warnings)
# The same floating-point rules as the engine: a procedure's measurements (settled heights,
# peak deflections) are part of the results that must be bit-identical on every machine.
# The committed results the presets' figures are read from (preset_figures.cpp).
target_compile_definitions(wetbase_virtual_tests PRIVATE
  WETBASE_DEFAULT_RESULTS_DIR="${PROJECT_SOURCE_DIR}/bench/results")
target_compile_options(wetbase_virtual_tests PRIVATE -fno-math-errno -ffp-contract=off)
