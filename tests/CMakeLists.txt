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
  calib/test_translation.cpp
  calib/test_soil_water.cpp
  calib/test_targets.cpp
  calib/test_dem_fit.cpp
  calib/test_predict.cpp
  service/test_scene_json.cpp
  service/test_pareto.cpp
  service/test_preset_figures.cpp
)
target_include_directories(wetbase_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(wetbase_tests PRIVATE WETBASE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(wetbase_tests PRIVATE wetbase_service_lib Catch2::Catch2 wetbase_warnings)
catch_discover_tests(wetbase_tests)

# The executable itself: help, version, a valid scene, an invalid one (exit 2), and the bench
# on a small bed with its own cache directory.
set(WETBASE_EXE $<TARGET_FILE:wetbase>)
add_test(NAME cli.help COMMAND ${WETBASE_EXE} --help)
set_tests_properties(cli.help PROPERTIES PASS_REGULAR_EXPRESSION "run SCENE.json.*bench.*demo")
add_test(NAME cli.version COMMAND ${WETBASE_EXE} --version)
set_tests_properties(cli.version PROPERTIES PASS_REGULAR_EXPRESSION "wetbase ${PROJECT_VERSION}")
add_test(NAME cli.run_example COMMAND ${WETBASE_EXE} run ${PROJECT_SOURCE_DIR}/examples/two-spheres.json --until 0.01 --json)
set_tests_properties(cli.run_example PROPERTIES PASS_REGULAR_EXPRESSION "\"state_hash\":\"[0-9a-f]+\"")
add_test(NAME cli.run_wet_example COMMAND ${WETBASE_EXE} run ${PROJECT_SOURCE_DIR}/examples/wet-drop-under-lid.json --until 0.005 --json)
set_tests_properties(cli.run_wet_example PROPERTIES PASS_REGULAR_EXPRESSION "\"name\":\"lid\"")
add_test(NAME cli.run_invalid COMMAND ${WETBASE_EXE} run ${CMAKE_CURRENT_SOURCE_DIR}/service/bad_scene.json --json)
set_tests_properties(cli.run_invalid PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.run_invalid_message COMMAND ${WETBASE_EXE} run ${CMAKE_CURRENT_SOURCE_DIR}/service/bad_scene.json --json)
set_tests_properties(cli.run_invalid_message PROPERTIES PASS_REGULAR_EXPRESSION "\"field\":\"bodies\\[0\\]\\.mass_kg\"")
add_test(NAME cli.bench_small COMMAND ${WETBASE_EXE} bench --particles 300 --steps 200 --threads 1 --json --settle-cap 0.02
         --cache-dir ${CMAKE_CURRENT_BINARY_DIR}/bench-cache)
set_tests_properties(cli.bench_small PROPERTIES PASS_REGULAR_EXPRESSION "\"huge_pages\":true.*\"particle_steps_per_s\":[0-9.e+]+.*\"state_hash\"")
# The simulating commands restart with glibc's huge-page tunable (service/main.cpp), unless told
# not to: the same bed, the same hash, without them.
add_test(NAME cli.bench_small_no_huge_pages COMMAND ${CMAKE_COMMAND} -E env WETBASE_HUGE_PAGES=0
         ${WETBASE_EXE} bench --particles 300 --steps 200 --threads 1 --json --settle-cap 0.02
         --cache-dir ${CMAKE_CURRENT_BINARY_DIR}/bench-cache-no-huge-pages)
set_tests_properties(cli.bench_small_no_huge_pages PROPERTIES PASS_REGULAR_EXPRESSION "\"huge_pages\":false")

# Virtual tests through the command line: bad options and scenes are refused with the field
# and its range (exit 2); a stopped and resumed run matches a straight one.
add_test(NAME cli.lwd_bad_friction COMMAND ${WETBASE_EXE} lwd --friction 3 --json)
set_tests_properties(cli.lwd_bad_friction PROPERTIES PASS_REGULAR_EXPRESSION "--friction must be a number in \\[0, 2\\]")
add_test(NAME cli.dcp_bad_model COMMAND ${WETBASE_EXE} dcp --moisture-model wet)
set_tests_properties(cli.dcp_bad_model PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.lwd_scene_unknown_field COMMAND ${WETBASE_EXE} lwd --scene ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad-procedure.json --json)
set_tests_properties(cli.lwd_scene_unknown_field PROPERTIES PASS_REGULAR_EXPRESSION "\"field\":\"procedure.lwd.plate_diameter_m\".*unknown field")
add_test(NAME cli.lwd_hold_range COMMAND ${WETBASE_EXE} lwd --hold-until 300 --json)
set_tests_properties(cli.lwd_hold_range PROPERTIES PASS_REGULAR_EXPRESSION "\"field\":\"--hold-until\".*in \\[0, 100\\]")
add_test(NAME cli.lwd_resume COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/resume.sh ${WETBASE_EXE}
         ${CMAKE_CURRENT_SOURCE_DIR}/cli/tiny-lwd.json ${CMAKE_CURRENT_BINARY_DIR}/resume-work 150000)
add_test(NAME cli.lwd_resume_older_progress COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/resume.sh
         ${WETBASE_EXE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/tiny-lwd.json
         ${CMAKE_CURRENT_BINARY_DIR}/resume-older-work 150000 older)
# A finished run branched into one more cycle or blow (bench/branch_run.py, docs/accuracy.md).
add_test(NAME cli.lwd_branch_cycle COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/branch_cycle.sh
         ${WETBASE_EXE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/tiny-lwd.json
         ${CMAKE_CURRENT_BINARY_DIR}/branch-work ${PROJECT_SOURCE_DIR}/bench/branch_run.py)
add_test(NAME cli.dcp_branch_blow COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/branch_cycle.sh
         ${WETBASE_EXE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/tiny-dcp.json
         ${CMAKE_CURRENT_BINARY_DIR}/branch-dcp-work ${PROJECT_SOURCE_DIR}/bench/branch_run.py)

# Moisture models through the command line: liquid bridges sized after the drop survive a
# stop and resume (the distribution is in progress.json); physical inputs out of range are
# refused naming the option.
add_test(NAME cli.lwd_bridge_resume COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/resume.sh ${WETBASE_EXE}
         ${CMAKE_CURRENT_SOURCE_DIR}/cli/tiny-lwd-bridge.json ${CMAKE_CURRENT_BINARY_DIR}/bridge-work 150000)
add_test(NAME cli.lwd_bridge_moisture_range COMMAND ${WETBASE_EXE} lwd --moisture-model liquid-bridge
         --moisture-pct 300 --json)
set_tests_properties(cli.lwd_bridge_moisture_range PROPERTIES PASS_REGULAR_EXPRESSION
                     "\"field\":\"--moisture-pct\".*in \\(0, 30\\] %")
add_test(NAME cli.dcp_composition_range COMMAND ${WETBASE_EXE} dcp --moisture-model composition
         --moisture-vol-pct 45 --silt-pct 20 --json)
set_tests_properties(cli.dcp_composition_range PROPERTIES PASS_REGULAR_EXPRESSION
                     "\"field\":\"--moisture-vol-pct\".*between 1500 and 4 kPa")
add_test(NAME cli.lwd_option_needs_model COMMAND ${WETBASE_EXE} lwd --silt-pct 20 --json)
set_tests_properties(cli.lwd_option_needs_model PROPERTIES PASS_REGULAR_EXPRESSION
                     "\"field\":\"--silt-pct\".*needs --moisture-model")

# Calibration through the command line: a fit from sweep records (synthetic, from eqs 24 and
# 31 with noise), predictions from the table alone and with the fit, and bad input.
add_test(NAME cli.fit_synthetic COMMAND ${WETBASE_EXE} fit --results ${CMAKE_CURRENT_SOURCE_DIR}/cli/synthetic-sweep.jsonl
         --out ${CMAKE_CURRENT_BINARY_DIR}/synthetic-fit.json)
set_tests_properties(cli.fit_synthetic PROPERTIES PASS_REGULAR_EXPRESSION "fit-[0-9a-f]+ from 48 records \\(1 skipped\\)")
add_test(NAME cli.predict_table COMMAND ${WETBASE_EXE} predict --gn 4.2 --moisture-pct 8.5 --json)
set_tests_properties(cli.predict_table PROPERTIES PASS_REGULAR_EXPRESSION "\"available\":false.*\"dpi_mm_per_blow\":[0-9.]+.*\"deflection_um\":[0-9.]+.*\"target_table\":\"report-planes-reconstruction.csv\"")
add_test(NAME cli.predict_with_fit COMMAND ${WETBASE_EXE} predict --gn 4.3 --moisture-pct 10 --json
         --fit ${CMAKE_CURRENT_BINARY_DIR}/synthetic-fit.json)
set_tests_properties(cli.predict_with_fit PROPERTIES DEPENDS cli.fit_synthetic
  PASS_REGULAR_EXPRESSION "\"fit_id\":\"fit-[0-9a-f]+\".*\"lwd\":\\{.*\"deflection_um\"")
add_test(NAME cli.predict_bad_moisture COMMAND ${WETBASE_EXE} predict --gn 4.2 --moisture-pct 300)
set_tests_properties(cli.predict_bad_moisture PROPERTIES PASS_REGULAR_EXPRESSION "--moisture-pct must be a number in \\[0, 100\\]")
add_test(NAME cli.predict_bad_moisture_exit COMMAND ${WETBASE_EXE} predict --gn 4.2 --moisture-pct nan)
set_tests_properties(cli.predict_bad_moisture_exit PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.predict_inverse COMMAND ${WETBASE_EXE} predict --gn 4.3 --moisture-pct 10 --json
         --fit ${CMAKE_CURRENT_BINARY_DIR}/synthetic-fit.json --measured-deflection-um 274 --measured-dpi-mm-per-blow 11.1)
set_tests_properties(cli.predict_inverse PROPERTIES DEPENDS cli.fit_synthetic
  PASS_REGULAR_EXPRESSION "\"consistent_parameters\":\\{.*\"points\":\\[\\{\"deflection_um\"")

# The exponential law without --exp-decay-mm runs with R_m = the specimen's volume-averaged radius
# (report Fig 106): tiny-lwd's spheres are 12 mm +/- 10 %, so it lies in [10.8, 13.2] mm.
add_test(NAME cli.exponential_default_decay_length COMMAND ${WETBASE_EXE} lwd
         --scene ${CMAKE_CURRENT_SOURCE_DIR}/cli/tiny-lwd.json --moisture-model exponential
         --exp-force-N 0.2251 --exp-cutoff-mm 1.0647 --json
         --cache-dir ${CMAKE_CURRENT_BINARY_DIR}/exp-cache)
set_tests_properties(cli.exponential_default_decay_length PROPERTIES PASS_REGULAR_EXPRESSION
                     "\"decay_length_mm\":1(0\\.[89]|1\\.|2\\.|3\\.[01])")

# The accuracy study in CI size: the tiny LWD scene at two step sizes and two seeds; the JSON
# carries the errors against the finer step and the seed spread (docs/accuracy.md).
add_test(NAME cli.study_accuracy_ci COMMAND ${WETBASE_EXE} study accuracy --test lwd
         --scene ${CMAKE_CURRENT_SOURCE_DIR}/cli/tiny-lwd.json --ladder ci --seeds 2
         --cache-dir ${CMAKE_CURRENT_BINARY_DIR}/study-cache --json)
set_tests_properties(cli.study_accuracy_ci PROPERTIES PASS_REGULAR_EXPRESSION
                     "\"reference\":\"dt x0.50\".*\"reused_runs\":1,.*\"relative_sd\":[0-9.e+-]+")
add_test(NAME cli.study_bad_test COMMAND ${WETBASE_EXE} study accuracy --test cbr)
set_tests_properties(cli.study_bad_test PROPERTIES PASS_REGULAR_EXPRESSION "--test must be lwd or dcp")

# The settled bed exported for another code (bench/vs-liggghts.sh): the container, materials and
# step header, then one row per particle; LIGGGHTS' data file and input are written from it.
add_test(NAME cli.bench_export_bed
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/export_bed.sh ${WETBASE_EXE}
                 ${PROJECT_SOURCE_DIR}/bench/liggghts/make_input.py
                 ${CMAKE_CURRENT_BINARY_DIR}/bench-cache ${CMAKE_CURRENT_BINARY_DIR}/export-bed)
set_tests_properties(cli.bench_export_bed PROPERTIES DEPENDS cli.bench_small)
# Two copies of the binary compared by taking turns on one core (bench/ab_interleaved.py).
add_test(NAME cli.bench_ab_interleaved
         COMMAND python3 ${PROJECT_SOURCE_DIR}/bench/ab_interleaved.py ${WETBASE_EXE} ${WETBASE_EXE}
                 --steps 100 --rounds 2 --slice 0.02
                 "--bench-args=--particles 300 --settle-cap 0.02 --cache-dir ${CMAKE_CURRENT_BINARY_DIR}/bench-cache")
set_tests_properties(cli.bench_ab_interleaved PROPERTIES DEPENDS cli.bench_small
                     PASS_REGULAR_EXPRESSION "# median B/A [0-9.]+ over 2 rounds"
                     FAIL_REGULAR_EXPRESSION "hashes differ")
add_test(NAME cli.bench_dilute_fall COMMAND ${WETBASE_EXE} bench --scene dilute-fall --particles 300
         --steps 100 --threads 1 --json)
set_tests_properties(cli.bench_dilute_fall PROPERTIES PASS_REGULAR_EXPRESSION
                     "\"bed_from_cache\":null.*\"scene\":\"dilute-fall\"")
# The instrument scenes on the cached small bed: the plate and the cone move down under load.
foreach(instrument_scene lwd-cycle dcp-blow)
  add_test(NAME cli.bench_${instrument_scene}
           COMMAND ${WETBASE_EXE} bench --scene ${instrument_scene} --particles 300 --steps 1000
                   --threads 1 --json --settle-cap 0.02 --cache-dir ${CMAKE_CURRENT_BINARY_DIR}/bench-cache)
  set_tests_properties(cli.bench_${instrument_scene} PROPERTIES DEPENDS cli.bench_small
                       PASS_REGULAR_EXPRESSION
                       "\"body_displacement_mm\":[0-9][0-9.e+-]*,\"body_load_kN\":[0-9.e+-]+.*\"scene\":\"${instrument_scene}\"")
endforeach()

# --- db/ (issue [database]): the SQLite layer on its own, real files and processes ----------
add_executable(wetbase_db_tests
  main.cpp
  db/test_schema.cpp
  db/test_sweeps.cpp
  db/test_queue.cpp
  db/test_failures.cpp
  db/test_crash.cpp
)
target_include_directories(wetbase_db_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(wetbase_db_tests PRIVATE wetbase_db Catch2::Catch2 wetbase_warnings)
catch_discover_tests(wetbase_db_tests TEST_PREFIX "db.")
