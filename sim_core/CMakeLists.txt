# The DEM engine: World (Model + State), contact and moisture laws, walls and bodies, the
# neighbour grid, the integrator, the thread team, checkpoints. It links nothing of ours
# (tests/CMakeLists.txt builds wetbase_engine_tests against it alone).
add_library(wetbase_sim_core
  material.cpp
  contact_batch.cpp
  integrate.cpp
  neighbor_grid.cpp
  rigid_bodies.cpp
  time_step.cpp
  world.cpp
  scene_validation.cpp
  pair_partition.cpp
  force_pass.cpp
  health_check.cpp
  load_balance.cpp
  checkpoint.cpp
  liquid_bridge.cpp
  thread_team.cpp
)
target_include_directories(wetbase_sim_core PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(wetbase_sim_core PUBLIC Threads::Threads PRIVATE wetbase_warnings)
# sqrt is the hot path of the contact kernel: without errno it is one instruction, with the
# same IEEE result.
# No contraction into fused multiply-add: the kernel's AVX2 / AVX-512 versions must round like
# the portable one (bit-identical results on every machine).
target_compile_options(wetbase_sim_core PRIVATE -fno-math-errno -ffp-contract=off)
# WETBASE_X86_INTRINSICS (kernel_clones.hpp) is 0 or 1 and tested with #if: an undefined macro in
# an #if is an error, so a file that tests it without the header cannot compile.
target_compile_options(wetbase_sim_core PRIVATE -Wundef)
# The batched kernels (contact_batch.cpp; the liquid bridges' gap forces in liquid_bridge.cpp)
# compute both sides of their selects (a division or square root whose lane is then discarded);
# telling the compiler that nothing traps lets it vectorise them. Floating-point exceptions are
# never enabled in wetbase, and rounding is unchanged.
set_source_files_properties(contact_batch.cpp integrate.cpp liquid_bridge.cpp PROPERTIES COMPILE_OPTIONS
                            -fno-trapping-math)

add_subdirectory(virtual_tests)
