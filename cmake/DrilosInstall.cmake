# Install rules and the exported CMake package (find_package(drilos)).
#
#   cmake --install build/release --prefix /opt/drilos
#
# installs the executables (bin/), the public headers (include/drilos/...), the static
# libraries (lib/), the presets and shipped data (share/drilos/data, where the executables
# look for presets next to bin/), and lib/cmake/drilos/drilosConfig.cmake, which gives
# drilos::base, drilos::core, drilos::ml, drilos::calib and drilos::pipeline.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(DRILOS_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/drilos)

# Exported names: drilos_core -> drilos::core, ...
foreach(module base core ml calib pipeline)
  set_target_properties(drilos_${module} PROPERTIES EXPORT_NAME ${module})
endforeach()

# Source-tree include paths are for the build tree only; the installed targets get
# include/ from INCLUDES DESTINATION below. (drilos_pipeline's own CMakeLists sets a plain
# path; it is wrapped here.)
set_target_properties(drilos_pipeline PROPERTIES INTERFACE_INCLUDE_DIRECTORIES
  "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/pipeline/include>")

# A consumer must compile with the -march the libraries were built with: Eigen's alignment
# of fixed-size types in the public structs depends on the vector instruction set.
if(CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo)$")
  target_compile_options(drilos_base INTERFACE $<INSTALL_INTERFACE:-march=${DRILOS_ARCH}>)
endif()
# Libraries of a sanitizer build (the asan preset) call the ASan and UBSan runtimes: a
# consumer links them too, and compiles with them: under -fsanitize=address Eigen allocates
# through its own aligned malloc (it trusts glibc's alignment only without ASan), so an Eigen
# vector made in the library and freed in a consumer compiled without ASan is a bad free
# (found by the asan suite's install test, 2026-12-18).
if(DRILOS_SANITIZE)
  target_compile_options(drilos_base INTERFACE $<INSTALL_INTERFACE:-fsanitize=address,undefined>)
  target_link_options(drilos_base INTERFACE $<INSTALL_INTERFACE:-fsanitize=address,undefined>)
endif()

install(TARGETS drilos_base drilos_core drilos_ml drilos_calib drilos_pipeline drilos_warnings
  EXPORT drilosTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS drilos drilos-pack drilos-simulate drilos-sweep drilos-train drilos-experiment
                drilos-calibrate drilos-report
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

foreach(dir core/base/include core/include ml/include calib/include pipeline/include)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/drilos DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          FILES_MATCHING PATTERN "*.hpp")
endforeach()
install(FILES ${PROJECT_BINARY_DIR}/generated/drilos/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/drilos)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/drilos/data)

install(EXPORT drilosTargets NAMESPACE drilos:: DESTINATION ${DRILOS_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/drilosConfig.cmake.in
  ${PROJECT_BINARY_DIR}/drilosConfig.cmake INSTALL_DESTINATION ${DRILOS_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/drilosConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/drilosConfig.cmake ${PROJECT_BINARY_DIR}/drilosConfigVersion.cmake
        DESTINATION ${DRILOS_INSTALL_CMAKEDIR})
