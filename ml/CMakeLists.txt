# drilos::ml — random forest regressor (multi-output and per-output), importances,
# metrics, model I/O. Knows Eigen and the standard library; HDF5 only through drilos::base.
add_library(drilos_ml STATIC
  src/tree_builder.cpp
  src/forest.cpp
  src/forest_predict.cpp
  src/forest_io.cpp
  src/dataset.cpp
  src/metrics.cpp
  src/train.cpp)
add_library(drilos::ml ALIAS drilos_ml)
target_include_directories(drilos_ml PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(drilos_ml PUBLIC drilos::base Eigen3::Eigen OpenMP::OpenMP_CXX
                                PRIVATE drilos_warnings)
# No fused multiply-add contraction: the same sums on every path and machine flag set.
target_compile_options(drilos_ml PRIVATE -ffp-contract=off)
