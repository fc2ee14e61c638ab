# A tiny project built against an installed drilos (tests/install/install_consumer.sh).
cmake_minimum_required(VERSION 3.25)
project(drilos_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(drilos 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE drilos::base drilos::core drilos::ml drilos::calib drilos::pipeline)
