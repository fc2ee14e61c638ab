# drilos::core — packing, DEM, pore network, drainage, coupling, observables, state I/O.
# Knows Eigen, CGAL (inside core/src/pore only), HDF5 (through drilos::base). Never ml or calib.
add_subdirectory(base)

set(DRILOS_CORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/version.cpp)
# One fragment per module, each listing its sources explicitly.
include(src/dem/sources.cmake)
include(src/packing/sources.cmake)
include(src/pore/sources.cmake)
include(src/drainage/sources.cmake)
include(src/coupling/sources.cmake)

add_library(drilos_core STATIC ${DRILOS_CORE_SOURCES})
add_library(drilos::core ALIAS drilos_core)
target_include_directories(drilos_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(drilos_core
  PUBLIC drilos::base Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE CGAL::CGAL HDF5::HDF5 drilos_warnings)
