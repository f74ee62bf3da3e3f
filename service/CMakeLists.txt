add_library(wetbase_service_lib
  moisture.cpp
  scene_json.cpp
  summary.cpp
  study_json.cpp
  calib_json.cpp
  args.cpp
  cmd_run.cpp
  cmd_bench.cpp
  cmd_demo.cpp
  cmd_test.cpp
  cmd_calib.cpp
  cmd_study.cpp
  cmd_db.cpp
)
target_include_directories(wetbase_service_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(wetbase_service_lib
  PUBLIC wetbase_virtual_tests wetbase_calib wetbase_db nlohmann_json::nlohmann_json
  PRIVATE wetbase_warnings)

add_executable(wetbase main.cpp)
target_link_libraries(wetbase PRIVATE wetbase_service_lib wetbase_warnings)
target_compile_definitions(wetbase_service_lib PRIVATE
  WETBASE_DEFAULT_TARGET_TABLE="${PROJECT_SOURCE_DIR}/data/targets/report-planes-reconstruction.csv"
  WETBASE_DEFAULT_MOISTURE_TABLE="${PROJECT_SOURCE_DIR}/data/moisture/gupta-larson-1979.csv")
