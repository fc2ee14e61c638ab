# drilos::base — generic utilities with no soil physics: errors, HDF5 I/O, strict TOML
# configs, atomic outputs, hashing, portable random numbers. Linked by core, ml and calib.
add_library(drilos_base STATIC
  src/error.cpp
  src/atomic_file.cpp
  src/folder_lock.cpp
  src/h5.cpp
  src/toml_config.cpp
  src/doc_tree.cpp
  src/csv_table.cpp)
add_library(drilos::base ALIAS drilos_base)
target_include_directories(drilos_base PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
target_link_libraries(drilos_base
  PUBLIC Eigen3::Eigen
  PRIVATE HDF5::HDF5 tomlplusplus::tomlplusplus drilos_warnings)
set_target_properties(drilos_base PROPERTIES POSITION_INDEPENDENT_CODE ON)
