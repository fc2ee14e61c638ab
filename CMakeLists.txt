cmake_minimum_required(VERSION 3.25)
project(drilos VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "DEM-2PFV drainage shrinkage of aggregated soil, random-forest calibration")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(DrilosOptions)

option(DRILOS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DRILOS_BUILD_BENCH "Build the benchmarks in tests/bench" ON)

# Dependencies: all Debian packages, installed by scripts/install-deps.sh
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(NLopt REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)

# Version string recorded as provenance in every output file
configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/drilos/version.hpp @ONLY)

add_subdirectory(core)
add_subdirectory(ml)
add_subdirectory(calib)
add_subdirectory(pipeline)

if(DRILOS_BUILD_TESTS OR DRILOS_BUILD_BENCH)
  enable_testing()
  add_subdirectory(tests)
endif()

include(DrilosInstall)
