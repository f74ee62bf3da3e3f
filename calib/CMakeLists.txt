# calib: target data, grading number, suction, fits, translation, prediction (issue
# [calibration]). Knows result records, not the engine.
add_library(wetbase_calib
  translation.cpp
  grading.cpp
  targets.cpp
  dem_fit.cpp
  least_squares.cpp
  predict.cpp
  soil_water.cpp
  calibration.cpp
)
target_include_directories(wetbase_calib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(wetbase_calib PUBLIC Eigen3::Eigen NLopt::nlopt_cxx PRIVATE wetbase_warnings)
