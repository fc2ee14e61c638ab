# Compiler flags and helper functions shared by every drilos target.

# Warnings as an interface target, linked privately by every drilos target.
add_library(drilos_warnings INTERFACE)
target_compile_options(drilos_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)

# Release builds: -O3 and -march=native by default (drilos is built where it runs: on an
# AVX-512 machine the contact kernel gains ~8 % from the 32 vector registers), x86-64-v3
# (AVX2/FMA) where the compiler cannot target the host. For a binary that must run on other
# machines, configure with -DDRILOS_ARCH=x86-64-v3 (or x86-64-v2: the DEM then uses its
# scalar law).
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=native DRILOS_HAVE_MARCH_NATIVE)
if(DRILOS_HAVE_MARCH_NATIVE)
  set(_drilos_default_arch native)
else()
  set(_drilos_default_arch x86-64-v3)
endif()
set(DRILOS_ARCH "${_drilos_default_arch}" CACHE STRING "Value of -march for optimised builds")
# GCC 12 flags its own AVX-512 intrinsic headers (the self-initialised _mm*_undefined_pd of
# avx512fintrin.h, GCC bug 105593, fixed in GCC 13) as maybe-uninitialized wherever Eigen
# vectorises with AVX-512: silenced in optimised builds on such targets only (debug and
# sanitizer builds, which take no -march, keep the warning).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13 AND
   NOT DRILOS_ARCH MATCHES "^x86-64(-v[23])?$")
  add_compile_options($<$<CONFIG:Release,RelWithDebInfo>:-Wno-maybe-uninitialized>)
endif()
add_compile_options($<$<CONFIG:Release,RelWithDebInfo>:-march=${DRILOS_ARCH}>)
string(REPLACE "-O2" "-O3" CMAKE_CXX_FLAGS_RELWITHDEBINFO "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG" CACHE STRING "" FORCE)

# Sanitizers (the asan preset)
option(DRILOS_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
if(DRILOS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# drilos_add_test(NAME name SOURCES a.cpp b.cpp LIBS drilos::core [LABELS l] [TIMEOUT s])
# One GoogleTest executable, registered with CTest test by test.
function(drilos_add_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main drilos_warnings)
  target_compile_definitions(${T_NAME} PRIVATE
    DRILOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DRILOS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}")
endfunction()
