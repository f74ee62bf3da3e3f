# The executable itself: help, version, a valid scene, an invalid one (exit 2), and the bench
# on a small bed with its own cache directory.
# Every CLI test states the exit status it expects: expect.py asserts the status and the message
# together (CTest's PASS_REGULAR_EXPRESSION ignores the status, WILL_FAIL accepts any non-zero).
set(WETBASE_EXE $<TARGET_FILE:wetbase>)
set(EXPECT python3 ${CMAKE_CURRENT_SOURCE_DIR}/expect.py)
add_test(NAME cli.help COMMAND ${EXPECT} 0 "run SCENE.json.*bench.*demo" -- ${WETBASE_EXE} --help)
add_test(NAME cli.version COMMAND ${EXPECT} 0 "^wetbase ${PROJECT_VERSION}\n$" -- ${WETBASE_EXE} --version)
add_test(NAME cli.run_example COMMAND ${EXPECT} 0 "\"state_hash\":\"[0-9a-f]{16}\"" --
         ${WETBASE_EXE} run ${PROJECT_SOURCE_DIR}/examples/two-spheres.json --until 0.01 --json)
add_test(NAME cli.run_wet_example COMMAND ${EXPECT} 0 "\"name\":\"lid\"" --
         ${WETBASE_EXE} run ${PROJECT_SOURCE_DIR}/examples/wet-drop-under-lid.json --until 0.005 --json)
add_test(NAME cli.run_invalid COMMAND ${EXPECT} 2 "invalid scene: bodies\\[0\\]\\.mass_kg: " --
         ${WETBASE_EXE} run ${PROJECT_SOURCE_DIR}/tests/service/bad_scene.json)
add_test(NAME cli.run_invalid_message COMMAND ${EXPECT} 2 "\"field\":\"bodies\\[0\\]\\.mass_kg\"" --
         ${WETBASE_EXE} run ${PROJECT_SOURCE_DIR}/tests/service/bad_scene.json --json)
# The small bed, settled afresh (its cache removed first), is the fixture bench_bed of the tests
# below that read its cache; cli/bench_small.py checks each promise from the JSON.
set(BENCH_SMALL python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench_small.py)
add_test(NAME cli.bench_small COMMAND ${BENCH_SMALL} setup ${WETBASE_EXE}
         ${CMAKE_CURRENT_BINARY_DIR}/bench-cache ${CMAKE_CURRENT_BINARY_DIR}/bench-small.json)
set_tests_properties(cli.bench_small PROPERTIES FIXTURES_SETUP bench_bed)
# The simulating commands restart with glibc's huge-page tunable (service/main.cpp), unless told
# not to: the same bed, settled afresh without them, gives the same state hash as cli.bench_small.
add_test(NAME cli.bench_small_no_huge_pages COMMAND ${BENCH_SMALL} no-huge-pages ${WETBASE_EXE}
         ${CMAKE_CURRENT_BINARY_DIR}/bench-cache-no-huge-pages ${CMAKE_CURRENT_BINARY_DIR}/bench-small.json)
set_tests_properties(cli.bench_small_no_huge_pages PROPERTIES FIXTURES_REQUIRED bench_bed)
# A damaged cached bed is refused, said so, and settled again to the same state.
add_test(NAME cli.bench_small_corrupt_cache COMMAND ${BENCH_SMALL} corrupt-cache ${WETBASE_EXE}
         ${CMAKE_CURRENT_BINARY_DIR}/bench-cache-corrupt ${CMAKE_CURRENT_BINARY_DIR}/bench-cache
         ${CMAKE_CURRENT_BINARY_DIR}/bench-small.json)
set_tests_properties(cli.bench_small_corrupt_cache PROPERTIES FIXTURES_REQUIRED bench_bed)

# Virtual tests through the command line: bad options and scenes are refused with the field
# and its range (exit 2); a stopped and resumed run matches a straight one.
add_test(NAME cli.lwd_bad_friction COMMAND ${EXPECT} 2 "\"field\":\"--friction\".*\"must be a number in \\[0, 2\\] \\(got 3\\)\"" --
         ${WETBASE_EXE} lwd --friction 3 --json)
add_test(NAME cli.dcp_bad_model COMMAND ${EXPECT} 2 "--moisture-model: must be one of none, .*\\(got \"wet\"\\)" --
         ${WETBASE_EXE} dcp --moisture-model wet)
add_test(NAME cli.lwd_scene_unknown_field COMMAND ${EXPECT} 2 "\"field\":\"procedure.lwd.plate_diameter_m\".*unknown field" --
         ${WETBASE_EXE} lwd --scene ${CMAKE_CURRENT_SOURCE_DIR}/bad-procedure.json --json)
add_test(NAME cli.lwd_hold_range COMMAND ${EXPECT} 2 "\"field\":\"--hold-until\".*in \\[0, 100\\]" --
         ${WETBASE_EXE} lwd --hold-until 300 --json)
add_test(NAME cli.lwd_resume COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/resume.sh ${WETBASE_EXE}
         ${CMAKE_CURRENT_SOURCE_DIR}/tiny-lwd.json ${CMAKE_CURRENT_BINARY_DIR}/resume-work 150000)
add_test(NAME cli.lwd_resume_older_progress COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/resume.sh
         ${WETBASE_EXE} ${CMAKE_CURRENT_SOURCE_DIR}/tiny-lwd.json
         ${CMAKE_CURRENT_BINARY_DIR}/resume-older-work 150000 older)
# --resume refuses a missing folder, a malformed progress.json, a damaged or missing checkpoint
# and options that change the run, leaving it as it was; a damaged specimen cache is dropped again.
add_test(NAME cli.lwd_resume_refusals COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/resume_refusals.sh ${WETBASE_EXE}
         ${CMAKE_CURRENT_SOURCE_DIR}/tiny-lwd.json ${CMAKE_CURRENT_BINARY_DIR}/resume-refusals-work 150000)
# A finished run branched into one more cycle or blow (bench/branch_run.py, docs/accuracy.md).
add_test(NAME cli.lwd_branch_cycle COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/branch_cycle.sh
         ${WETBASE_EXE} ${CMAKE_CURRENT_SOURCE_DIR}/tiny-lwd.json
         ${CMAKE_CURRENT_BINARY_DIR}/branch-work ${PROJECT_SOURCE_DIR}/bench/branch_run.py)
add_test(NAME cli.dcp_branch_blow COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/branch_cycle.sh
         ${WETBASE_EXE} ${CMAKE_CURRENT_SOURCE_DIR}/tiny-dcp.json
         ${CMAKE_CURRENT_BINARY_DIR}/branch-dcp-work ${PROJECT_SOURCE_DIR}/bench/branch_run.py)

# Moisture models through the command line: liquid bridges sized after the drop survive a
# stop and resume (the distribution is in progress.json); physical inputs out of range are
# refused naming the option.
add_test(NAME cli.lwd_bridge_resume COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/resume.sh ${WETBASE_EXE}
         ${CMAKE_CURRENT_SOURCE_DIR}/tiny-lwd-bridge.json ${CMAKE_CURRENT_BINARY_DIR}/bridge-work 150000)
add_test(NAME cli.lwd_bridge_moisture_range COMMAND ${EXPECT} 2 "\"field\":\"--moisture-pct\".*in \\(0, 30\\] %" --
         ${WETBASE_EXE} lwd --moisture-model liquid-bridge --moisture-pct 300 --json)
add_test(NAME cli.dcp_composition_range COMMAND ${EXPECT} 2 "\"field\":\"--moisture-vol-pct\".*between 1500 and 4 kPa" --
         ${WETBASE_EXE} dcp --moisture-model composition --moisture-vol-pct 45 --silt-pct 20 --json)
add_test(NAME cli.lwd_option_needs_model COMMAND ${EXPECT} 2 "\"field\":\"--silt-pct\".*needs --moisture-model" --
         ${WETBASE_EXE} lwd --silt-pct 20 --json)

# Calibration through the command line: a fit from sweep records (synthetic, from eqs 24 and
# 31 with noise), predictions from the table alone and with the fit, and bad input.
# cli.fit_synthetic removes the fit before writing it (fixture synthetic_fit) and checks the
# report forms' coefficients against the sweep's known ones (cli/fit_synthetic.py).
add_test(NAME cli.fit_synthetic COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/fit_synthetic.py ${WETBASE_EXE}
         ${CMAKE_CURRENT_SOURCE_DIR}/synthetic-sweep.jsonl ${CMAKE_CURRENT_BINARY_DIR}/synthetic-fit.json)
set_tests_properties(cli.fit_synthetic PROPERTIES FIXTURES_SETUP synthetic_fit)
add_test(NAME cli.fit_malformed_jsonl COMMAND ${EXPECT} 2 "malformed-sweep.jsonl:2: malformed JSON" --
         ${WETBASE_EXE} fit --results ${CMAKE_CURRENT_SOURCE_DIR}/malformed-sweep.jsonl)
add_test(NAME cli.predict_table COMMAND ${EXPECT} 0 "\"available\":false.*\"dpi_mm_per_blow\":[0-9.]+.*\"deflection_um\":[0-9.]+.*\"target_table\":\"report-planes-reconstruction.csv\"" --
         ${WETBASE_EXE} predict --gn 4.2 --moisture-pct 8.5 --json)
add_test(NAME cli.predict_with_fit COMMAND ${EXPECT} 0 "\"fit_id\":\"fit-[0-9a-f]+\".*\"lwd\":\\{.*\"deflection_um\"" --
         ${WETBASE_EXE} predict --gn 4.3 --moisture-pct 10 --json --fit ${CMAKE_CURRENT_BINARY_DIR}/synthetic-fit.json)
set_tests_properties(cli.predict_with_fit PROPERTIES FIXTURES_REQUIRED synthetic_fit)
add_test(NAME cli.predict_bad_moisture COMMAND ${EXPECT} 2 "--moisture-pct: must be a number in \\[0, 100\\] \\(got 300\\)" --
         ${WETBASE_EXE} predict --gn 4.2 --moisture-pct 300)
add_test(NAME cli.predict_bad_moisture_exit COMMAND ${EXPECT} 2 "--moisture-pct: must be a number in \\[0, 100\\] \\(got nan\\)" --
         ${WETBASE_EXE} predict --gn 4.2 --moisture-pct nan)
add_test(NAME cli.predict_inverse COMMAND ${EXPECT} 0 "\"consistent_parameters\":\\{.*\"points\":\\[\\{\"deflection_um\"" --
         ${WETBASE_EXE} predict --gn 4.3 --moisture-pct 10 --json --fit ${CMAKE_CURRENT_BINARY_DIR}/synthetic-fit.json
         --measured-deflection-um 274 --measured-dpi-mm-per-blow 11.1)
set_tests_properties(cli.predict_inverse PROPERTIES FIXTURES_REQUIRED synthetic_fit)

# The exponential law without --exp-decay-mm runs with R_m = the specimen's volume-averaged radius
# (report Fig 106): tiny-lwd's spheres are 12 mm +/- 10 %, so it lies in [10.8, 13.2] mm.
add_test(NAME cli.exponential_default_decay_length COMMAND ${EXPECT} 0 "\"decay_length_mm\":1(0\\.[89]|1\\.|2\\.|3\\.[01])"
         --clean ${CMAKE_CURRENT_BINARY_DIR}/exp-cache --
         ${WETBASE_EXE} lwd --scene ${CMAKE_CURRENT_SOURCE_DIR}/tiny-lwd.json --moisture-model exponential
         --exp-force-N 0.2251 --exp-cutoff-mm 1.0647 --json --cache-dir ${CMAKE_CURRENT_BINARY_DIR}/exp-cache)

# The accuracy study in CI size: the tiny LWD scene at two step sizes and two seeds; the JSON
# carries the errors against the finer step and the seed spread (docs/accuracy.md).
add_test(NAME cli.study_accuracy_ci COMMAND ${EXPECT} 0 "\"reference\":\"dt x0.50\".*\"reused_runs\":1,.*\"relative_sd\":[0-9.e+-]+"
         --clean ${CMAKE_CURRENT_BINARY_DIR}/study-cache --
         ${WETBASE_EXE} study accuracy --test lwd --scene ${CMAKE_CURRENT_SOURCE_DIR}/tiny-lwd.json
         --ladder ci --seeds 2 --cache-dir ${CMAKE_CURRENT_BINARY_DIR}/study-cache --json)
add_test(NAME cli.study_bad_test COMMAND ${EXPECT} 2 "--test: must be lwd or dcp \\(got 'cbr'\\)" --
         ${WETBASE_EXE} study accuracy --test cbr)

# The settled bed exported for another code (bench/vs-liggghts.sh): the container, materials and
# step header, then one row per particle; LIGGGHTS' data file and input are written from it.
add_test(NAME cli.bench_export_bed
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/export_bed.sh ${WETBASE_EXE}
                 ${PROJECT_SOURCE_DIR}/bench/liggghts/make_input.py
                 ${CMAKE_CURRENT_BINARY_DIR}/bench-cache ${CMAKE_CURRENT_BINARY_DIR}/export-bed)
set_tests_properties(cli.bench_export_bed PROPERTIES FIXTURES_REQUIRED bench_bed)
# Two copies of the binary compared by taking turns on one core (bench/ab_interleaved.py).
add_test(NAME cli.bench_ab_interleaved
         COMMAND ${EXPECT} 0 "# median B/A [0-9.]+ over 2 rounds" --not "hashes differ" --
                 python3 ${PROJECT_SOURCE_DIR}/bench/ab_interleaved.py ${WETBASE_EXE} ${WETBASE_EXE}
                 --steps 100 --rounds 2 --slice 0.02
                 "--bench-args=--particles 300 --settle-cap 0.02 --cache-dir ${CMAKE_CURRENT_BINARY_DIR}/bench-cache")
set_tests_properties(cli.bench_ab_interleaved PROPERTIES FIXTURES_REQUIRED bench_bed)
add_test(NAME cli.bench_dilute_fall COMMAND ${EXPECT} 0 "\"bed_from_cache\":null.*\"scene\":\"dilute-fall\"" --
         ${WETBASE_EXE} bench --scene dilute-fall --particles 300 --steps 100 --threads 1 --json)
# The instrument scenes on the cached small bed: the plate and the cone move down under load
# (body_displacement_mm > 0, checked by cli/bench_small.py).
foreach(instrument_scene lwd-cycle dcp-blow)
  add_test(NAME cli.bench_${instrument_scene} COMMAND ${BENCH_SMALL} instrument ${WETBASE_EXE}
           ${CMAKE_CURRENT_BINARY_DIR}/bench-cache ${instrument_scene})
  set_tests_properties(cli.bench_${instrument_scene} PROPERTIES FIXTURES_REQUIRED bench_bed)
endforeach()

# --- the database commands (issue [database]): import, export, sweep list, db check|backup --
# On real files: the committed result files of bench/results imported into a fresh database in
# the build folder (scratch files there, removed before each writes them).
set(DB_CLI python3 ${CMAKE_CURRENT_SOURCE_DIR}/db_cli.py)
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
