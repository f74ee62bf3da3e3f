add_executable(wetbase_tests
  main.cpp
  sim_core/test_material.cpp
  sim_core/test_collision.cpp
  sim_core/test_contact_memo.cpp
  sim_core/test_contact_batch.cpp
  sim_core/test_moisture.cpp
  sim_core/test_geometry.cpp
  sim_core/test_determinism.cpp
  sim_core/test_thread_team.cpp
  sim_core/test_health.cpp
  sim_core/test_load_balance.cpp
  sim_core/test_liquid_bridge.cpp
  sim_core/test_stability.cpp
  sim_core/test_integrate.cpp
  sim_core/virtual_tests/test_procedures.cpp
  sim_core/virtual_tests/test_bench_scenes.cpp
  sim_core/virtual_tests/test_generate.cpp
  sim_core/virtual_tests/test_pareto.cpp
  sim_core/virtual_tests/test_preset_figures.cpp
  calib/test_translation.cpp
  calib/test_soil_water.cpp
  calib/test_targets.cpp
  calib/test_dem_fit.cpp
  calib/test_predict.cpp
  service/test_scene_json.cpp
)
target_include_directories(wetbase_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(wetbase_tests PRIVATE WETBASE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(wetbase_tests PRIVATE wetbase_service_lib Catch2::Catch2 wetbase_warnings)
catch_discover_tests(wetbase_tests)

# The executable through its command line: tests/cli/CMakeLists.txt.
add_subdirectory(cli)

# ---------------------------------------------------------------------------------------------
# The engine alone: wetbase_engine_tests links wetbase_sim_core and Catch2 and nothing else, so
# its compiling and linking shows that the engine needs nothing from the virtual tests, calib,
# db or service. The whole archive is linked, every object of the engine library and not only
# those the tests call, so any symbol the engine takes from another library fails the link. It
# holds the golden data tests (tests/sim_core/golden/README.md); wetbase_golden_gen regenerates
# their files (scripts/regen-golden.sh), on the engine alone too.
add_executable(wetbase_engine_tests
  main.cpp
  sim_core/golden/test_golden.cpp
)
target_include_directories(wetbase_engine_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(wetbase_engine_tests PRIVATE WETBASE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(wetbase_engine_tests PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,wetbase_sim_core>"
                      Catch2::Catch2 wetbase_warnings)
catch_discover_tests(wetbase_engine_tests)

add_executable(wetbase_golden_gen sim_core/golden/golden_gen.cpp)
target_include_directories(wetbase_golden_gen PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(wetbase_golden_gen PRIVATE wetbase_sim_core wetbase_warnings)

# --- db/ (issue [database]): the SQLite layer on its own, real files and processes ----------
add_executable(wetbase_db_tests
  main.cpp
  db/test_schema.cpp
  db/test_sweeps.cpp
  db/test_queue.cpp
  db/test_failures.cpp
  db/test_crash.cpp
  db/test_import.cpp
)
target_include_directories(wetbase_db_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(wetbase_db_tests PRIVATE wetbase_db Catch2::Catch2 wetbase_warnings)
catch_discover_tests(wetbase_db_tests TEST_PREFIX "db.")
