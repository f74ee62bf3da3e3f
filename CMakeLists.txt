cmake_minimum_required(VERSION 3.25)
project(wetbase VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(WETBASE_WERROR "Treat compiler warnings as errors" ON)
option(WETBASE_BUILD_TESTS "Build the Catch2 tests" ON)
set(WETBASE_SANITIZE "" CACHE STRING
    "Comma-separated sanitizers for the whole build: address,undefined or thread")

option(WETBASE_DRY_ONLY "Benchmark-only: compile no moisture law (dry kernel comparison)" OFF)
if(WETBASE_DRY_ONLY)
  add_compile_definitions(WETBASE_DRY_ONLY)
  set(WETBASE_BUILD_TESTS OFF)
endif()

# Portable by default: -march=native would make golden numbers machine-dependent.
set(WETBASE_ARCH_FLAGS "" CACHE STRING "Extra code-generation flags, e.g. -march=native")

add_library(wetbase_warnings INTERFACE)
target_compile_options(wetbase_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                  -Wconversion -Wno-sign-conversion)
if(WETBASE_WERROR)
  target_compile_options(wetbase_warnings INTERFACE -Werror)
endif()
if(WETBASE_ARCH_FLAGS)
  separate_arguments(_arch UNIX_COMMAND "${WETBASE_ARCH_FLAGS}")
  target_compile_options(wetbase_warnings INTERFACE ${_arch})
endif()
if(WETBASE_SANITIZE)
  # GCC 12 reports false maybe-uninitialized warnings inside libstdc++ <regex> (pulled in by
  # Catch2) when sanitizers are on; that one warning is not an error in sanitizer builds.
  add_compile_options(-fsanitize=${WETBASE_SANITIZE} -fno-omit-frame-pointer -g
                      $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  add_link_options(-fsanitize=${WETBASE_SANITIZE})
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt CONFIG REQUIRED PATHS /usr/lib/x86_64-linux-gnu/cmake/nlopt_cxx NO_DEFAULT_PATH)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# Version string shared by the executable and the checkpoint / cache keys.
configure_file(sim_core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/sim_core/version.hpp @ONLY)

add_subdirectory(sim_core)
add_subdirectory(calib)
add_subdirectory(db)
add_subdirectory(service)
add_subdirectory(bench)

if(WETBASE_BUILD_TESTS)
  enable_testing()
  find_package(Catch2 2 REQUIRED)
  include(Catch)
  add_subdirectory(tests)
endif()
