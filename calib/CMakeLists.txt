# calib: target data, grading number, suction, fits, translation, prediction (issue [calibration]).
# Until its sources land it is an interface target carrying its dependencies, so that the
# dependency graph of DESIGN.md is fixed from the start.
add_library(wetbase_calib INTERFACE)
target_link_libraries(wetbase_calib INTERFACE Eigen3::Eigen NLopt::nlopt_cxx)
