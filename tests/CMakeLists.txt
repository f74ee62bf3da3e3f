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

# --- the database commands (issue [database]): import, export, sweep list, db check|backup --
# On real files: the committed result files of bench/results imported into a fresh database in
# the build folder (scratch files there, removed before each writes them).
set(DB_CLI python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/db_cli.py)
set(DB_DIR ${CMAKE_CURRENT_BINARY_DIR}/db-cli)
file(MAKE_DIRECTORY ${DB_DIR})
set(DB_QUICK ${PROJECT_SOURCE_DIR}/bench/results/sweep-quick.jsonl)
file(GLOB DB_REPORT_RESULTS ${PROJECT_SOURCE_DIR}/bench/results/report/*.json)
list(LENGTH DB_REPORT_RESULTS db_report_count)
math(EXPR db_file_count "${db_report_count} + 1")
add_test(NAME cli.db_import
         COMMAND ${EXPECT} 0
                 "sweep-quick.jsonl: 24 results, 24 imported, 0 already in the database \\(sweep 1, new\\).*imported [0-9]+ of [0-9]+ results from ${db_file_count} files"
                 --clean ${DB_DIR}/cli.db --clean ${DB_DIR}/cli.db-wal --clean ${DB_DIR}/cli.db-shm --
                 ${WETBASE_EXE} import --db ${DB_DIR}/cli.db ${DB_QUICK} ${DB_REPORT_RESULTS})
set_tests_properties(cli.db_import PROPERTIES FIXTURES_SETUP db_cli)
# Idempotent: the same files again store nothing (a run is known by test, seed and state hash).
add_test(NAME cli.db_reimport
         COMMAND ${EXPECT} 0 "sweep-quick.jsonl: 24 results, 0 imported, 24 already in the database\n.*imported 0 of [0-9]+ results"
                 --not "[1-9][0-9]* imported" --
                 ${WETBASE_EXE} import --db ${DB_DIR}/cli.db ${DB_QUICK} ${DB_REPORT_RESULTS})
# The export has one row per distinct result, with the numbers of the source files exactly.
add_test(NAME cli.db_export_matches_sources
         COMMAND ${DB_CLI} export-check ${WETBASE_EXE} ${DB_DIR}/cli.db ${DB_QUICK} ${DB_REPORT_RESULTS})
# An export (jsonl) seeds a fresh database that exports the same rows.
add_test(NAME cli.db_export_import_roundtrip
         COMMAND ${DB_CLI} roundtrip ${WETBASE_EXE} ${DB_DIR}/cli.db ${DB_DIR})
add_test(NAME cli.db_backup
         COMMAND ${EXPECT} 0 "cli.db: backed up to .*backup.db \\([0-9]+ bytes\\)"
                 --clean ${DB_DIR}/backup.db --clean ${DB_DIR}/backup.db-wal
                 --clean ${DB_DIR}/backup.db-shm -- ${WETBASE_EXE} db backup --db ${DB_DIR}/cli.db
                 --out ${DB_DIR}/backup.db)
set_tests_properties(cli.db_backup PROPERTIES FIXTURES_SETUP db_backup)
add_test(NAME cli.db_check_backup
         COMMAND ${EXPECT} 0 "backup.db: ok" -- ${WETBASE_EXE} db check --db ${DB_DIR}/backup.db)
set_tests_properties(cli.db_check_backup PROPERTIES FIXTURES_REQUIRED db_backup)
add_test(NAME cli.db_corrupt_copy
         COMMAND ${DB_CLI} corrupt ${DB_DIR}/backup.db ${DB_DIR}/corrupt.db)
add_test(NAME cli.db_check_corrupt
         COMMAND ${EXPECT} 1 "corrupt.db: damaged.*(malformed|restore the last backup)" --not "corrupt.db: ok" --
                 ${WETBASE_EXE} db check --db ${DB_DIR}/corrupt.db)
set_tests_properties(cli.db_corrupt_copy PROPERTIES FIXTURES_SETUP db_corrupt
                     FIXTURES_REQUIRED db_backup)
set_tests_properties(cli.db_check_corrupt PROPERTIES FIXTURES_REQUIRED db_corrupt)
add_test(NAME cli.db_stale_index_copy
         COMMAND ${DB_CLI} stale-index ${DB_DIR}/backup.db ${DB_DIR}/stale-index.db)
add_test(NAME cli.db_check_stale_index
         COMMAND ${EXPECT} 1 "stale-index.db: damaged \\([0-9]+ problems; restore the last backup\\):\n  row 1 missing from index results_tau_friction" --
                 ${WETBASE_EXE} db check --db ${DB_DIR}/stale-index.db)
set_tests_properties(cli.db_stale_index_copy PROPERTIES FIXTURES_SETUP db_stale_index
                     FIXTURES_REQUIRED db_backup)
set_tests_properties(cli.db_check_stale_index PROPERTIES FIXTURES_REQUIRED db_stale_index)
add_test(NAME cli.db_newer_copy COMMAND ${DB_CLI} newer ${DB_DIR}/backup.db ${DB_DIR}/newer.db 99)
add_test(NAME cli.db_newer_refused
         COMMAND ${EXPECT} 2 "newer.db: its schema version 99 is newer than this wetbase knows \\(version [0-9]+\\)" --
                 ${WETBASE_EXE} export --db ${DB_DIR}/newer.db --sweep all)
set_tests_properties(cli.db_newer_copy PROPERTIES FIXTURES_SETUP db_newer
                     FIXTURES_REQUIRED db_backup)
set_tests_properties(cli.db_newer_refused PROPERTIES FIXTURES_REQUIRED db_newer)
set_tests_properties(cli.db_reimport cli.db_export_matches_sources cli.db_export_import_roundtrip
                     cli.db_backup PROPERTIES FIXTURES_REQUIRED db_cli)
add_test(NAME cli.db_import_malformed COMMAND ${DB_CLI} malformed ${WETBASE_EXE} ${DB_DIR} ${DB_QUICK})
add_test(NAME cli.db_import_conflict
         COMMAND ${DB_CLI} conflict ${WETBASE_EXE} ${DB_DIR}
                 ${PROJECT_SOURCE_DIR}/bench/results/report/report-lwd-dry-s1.json)
# Refusals of the arguments: exit 2, the field named.
add_test(NAME cli.db_check_missing_file
         COMMAND ${EXPECT} 2 "wetbase db: open database on .*no-such.db" --
                 ${WETBASE_EXE} db check --db ${DB_DIR}/no-such.db)
add_test(NAME cli.db_export_bad_format
         COMMAND ${EXPECT} 2 "--format: must be csv or jsonl \\(got 'xml'\\)" --
                 ${WETBASE_EXE} export --db ${DB_DIR}/cli.db --sweep all --format xml)
add_test(NAME cli.db_export_unknown_sweep
         COMMAND ${EXPECT} 2 "--sweep: no sweep 9999 in" --not "run_id," --
                 ${WETBASE_EXE} export --db ${DB_DIR}/cli.db --sweep 9999)
add_test(NAME cli.db_import_needs_files
         COMMAND ${EXPECT} 2 "\\(files\\): expected one or more" --
                 ${WETBASE_EXE} import --db ${DB_DIR}/unused.db)
set_tests_properties(cli.db_export_bad_format cli.db_export_unknown_sweep PROPERTIES
                     FIXTURES_REQUIRED db_cli)
