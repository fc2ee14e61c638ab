# Compiler flags and helper functions shared by every drilos target.

# Warnings as an interface target, linked privately by every drilos target.
add_library(drilos_warnings INTERFACE)
target_compile_options(drilos_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)

# Release builds: -O3 and x86-64-v3 by default (AVX2/FMA); override with DRILOS_ARCH.
set(DRILOS_ARCH "x86-64-v3" CACHE STRING "Value of -march for optimised builds")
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
    DRILOS_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}")
endfunction()
