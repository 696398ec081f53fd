cmake_minimum_required(VERSION 3.25)
project(sjacert VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# The executable lands at build/sjacert.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

option(SJACERT_BUILD_TESTS "Build the Catch2 test suite" ON)
option(SJACERT_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(Ceres REQUIRED)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
# PLplot's own CMake package references optional bindings that Debian splits into other
# packages, so it is found through pkg-config instead.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
find_package(Threads REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic)

add_subdirectory(model)
add_subdirectory(solvers)
add_subdirectory(analysis)
add_subdirectory(reports)
add_subdirectory(cli)

if(SJACERT_BUILD_TESTS)
  find_package(Catch2 2.13 REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SJACERT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests/bench)
endif()
