cmake_minimum_required(VERSION 3.25)
project(sjacert VERSION 0.3.0 LANGUAGES CXX)

# Tests, benchmarks, warnings and the output layout are the project's own business: a parent
# project that uses sjacert through add_subdirectory or FetchContent gets the libraries only.
option(SJACERT_BUILD_TESTS "Build the Catch2 test suite" ${PROJECT_IS_TOP_LEVEL})
option(SJACERT_BUILD_BENCHMARKS "Build the Google Benchmark targets" ${PROJECT_IS_TOP_LEVEL})
option(SJACERT_INSTALL "Generate the install rules and the CMake package" ON)
option(SJACERT_BATCH_ISA_VARIANTS "Compile the batched kernel for AVX2 and AVX-512 too (chosen at run time)" ON)
option(SJACERT_FUZZ "Build the libFuzzer targets (clang); the whole build gets -fsanitize=fuzzer-no-link" OFF)
option(SJACERT_MPI "Use MPI when it is found: under mpirun the ranks share the Monte Carlo cases" ON)
set(SJACERT_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined (adds float-cast-overflow)")
option(SJACERT_WERROR "Treat compiler warnings as errors (the CI builds: .ci/run, .ci/sanitize, .ci/fuzz)" OFF)

# Shared libraries by default: a program linking sjacert then needs only its public
# dependencies (Eigen, nlohmann-json); NLopt, Ceres, PLplot and MPI stay private to the libraries
# that use them.  -DBUILD_SHARED_LIBS=OFF builds static libraries (the package then asks for
# every dependency).
if(PROJECT_IS_TOP_LEVEL AND NOT DEFINED BUILD_SHARED_LIBS)
  set(BUILD_SHARED_LIBS ON)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(PROJECT_IS_TOP_LEVEL)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  # The executable lands at build/sjacert.
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  add_compile_options(-Wall -Wextra -Wpedantic)
  if(SJACERT_WERROR)
    add_compile_options(-Werror)
  endif()
  if(SJACERT_SANITIZE)
    set(_sanitize "-fsanitize=${SJACERT_SANITIZE}")
    if(SJACERT_SANITIZE MATCHES "undefined")
      string(APPEND _sanitize ",float-cast-overflow")
    endif()
    add_compile_options(${_sanitize} -fno-omit-frame-pointer -fno-sanitize-recover=all)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      # GCC 12 under -fsanitize=address warns -Wmaybe-uninitialized inside libstdc++'s <regex>
      # (a std::function moved out of a _State temporary, bits/regex_automaton.h), reached from
      # Catch2's main and the scenario tests: a false positive,
      # https://gcc.gnu.org/bugzilla/show_bug.cgi?id=105616.  The sanitizers' instrumentation
      # defeats the warning's flow analysis, so it is off in this configuration only; the
      # Release build keeps it, as an error with SJACERT_WERROR.
      add_compile_options(-Wno-maybe-uninitialized)
    endif()
    if(SJACERT_SANITIZE MATCHES "address")
      # Under __SANITIZE_ADDRESS__ Eigen stops trusting malloc's 16-byte alignment and offsets its
      # blocks by hand, while the prebuilt (uninstrumented) Ceres library frees them with plain
      # free: the two halves of one Eigen allocation would disagree.  The sanitizer's allocator
      # returns 16-byte-aligned blocks, so tell our code the same as Ceres was compiled with.
      add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
    endif()
    add_link_options(${_sanitize})
  endif()
  if(SJACERT_FUZZ)
    add_compile_options(-fsanitize=fuzzer-no-link)
  endif()
endif()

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
# Array files a configuration may import (model/array_file.hpp): MAT-files through matio, the
# zip container of NumPy's .npz through libzip (by pkg-config: Debian's libzip CMake package
# references command-line tools that libzip-dev does not install).
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
find_package(Threads REQUIRED)
# Optional: without MPI (or with SJACERT_MPI=OFF) a run is always one process.
set(SJACERT_WITH_MPI OFF)
if(SJACERT_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only; the C++ bindings are deprecated
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(SJACERT_WITH_MPI ON)
  endif()
endif()
message(STATUS "sjacert: MPI ${SJACERT_WITH_MPI}")

include(GNUInstallDirs)
set(SJACERT_INCLUDE_INSTALL_DIR ${CMAKE_INSTALL_INCLUDEDIR}/sjacert)
# The installed executable and libraries find their sibling libraries wherever the prefix is.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
if(BUILD_SHARED_LIBS)
  set(SJACERT_STATIC_PACKAGE OFF)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # Calls inside one library may be inlined as in a static build (no ELF interposition).
    add_compile_options(-fno-semantic-interposition)
  endif()
else()
  set(SJACERT_STATIC_PACKAGE ON)
endif()

# sjacert_library(NAME FOLDER folder SOURCES ... [INTERNAL_HEADERS ...]): the library of one
# folder (model, solvers, analysis/certificate, ...), sjacert_NAME with the alias sjacert::NAME.
#
# Include roots.  Headers are included by their path from the repository root
# ("analysis/certificate/zeta.hpp"), but the root itself is on no library's include path: each
# library's include root is a directory of the build tree holding only its own folder (a
# symbolic link), and a library sees the roots of the libraries it links.  So an include that
# the dependency graph does not allow fails to compile (tests/layering checks that it does).
#
# Its public headers (every .hpp of the folder but the internal ones) install to
# include/sjacert/<folder>/.
function(sjacert_library name)
  cmake_parse_arguments(ARG "" "FOLDER" "SOURCES;INTERNAL_HEADERS" ${ARGN})
  set(root ${PROJECT_BINARY_DIR}/include_roots/${name})
  file(MAKE_DIRECTORY ${root}/${ARG_FOLDER})
  # One link per header of the folder itself (not of its sub-folders, which are libraries of
  # their own); a new header is linked at the next configuration.
  file(GLOB headers CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/${ARG_FOLDER} ${PROJECT_SOURCE_DIR}/${ARG_FOLDER}/*.hpp)
  foreach(h IN LISTS headers)
    if(NOT EXISTS ${root}/${ARG_FOLDER}/${h})
      file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${ARG_FOLDER}/${h} ${root}/${ARG_FOLDER}/${h} SYMBOLIC)
    endif()
  endforeach()
  add_library(sjacert_${name} ${ARG_SOURCES})
  add_library(sjacert::${name} ALIAS sjacert_${name})
  set_target_properties(sjacert_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  # Exported, so that a consumer that sets no standard builds against the headers.
  target_compile_features(sjacert_${name} PUBLIC cxx_std_20)
  target_include_directories(sjacert_${name} PUBLIC
    $<BUILD_INTERFACE:${root}>
    $<INSTALL_INTERFACE:${SJACERT_INCLUDE_INSTALL_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_property(GLOBAL APPEND PROPERTY SJACERT_LIBRARIES sjacert_${name})
  if(SJACERT_INSTALL)
    set(public ${headers})
    foreach(h IN LISTS ARG_INTERNAL_HEADERS)
      list(REMOVE_ITEM public ${h})
    endforeach()
    list(TRANSFORM public PREPEND ${PROJECT_SOURCE_DIR}/${ARG_FOLDER}/)
    install(FILES ${public} DESTINATION ${SJACERT_INCLUDE_INSTALL_DIR}/${ARG_FOLDER})
    install(TARGETS sjacert_${name} EXPORT sjacertTargets
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
            RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endfunction()

add_subdirectory(model)
add_subdirectory(solvers)
add_subdirectory(analysis)
add_subdirectory(reports)
add_subdirectory(cli)

# The one target a consumer links: every library of sjacert and the umbrella header
# <sjacert/sjacert.hpp>.
add_library(sjacert_sjacert INTERFACE)
add_library(sjacert::sjacert ALIAS sjacert_sjacert)
set_target_properties(sjacert_sjacert PROPERTIES EXPORT_NAME sjacert)
target_link_libraries(sjacert_sjacert INTERFACE sjacert::model sjacert::solvers sjacert::analysis sjacert::reports)
target_include_directories(sjacert_sjacert INTERFACE $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include_roots/umbrella>)
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/include_roots/umbrella/sjacert)
configure_file(sjacert.hpp ${PROJECT_BINARY_DIR}/include_roots/umbrella/sjacert/sjacert.hpp COPYONLY)

if(SJACERT_INSTALL)
  include(CMakePackageConfigHelpers)
  install(FILES sjacert.hpp DESTINATION ${SJACERT_INCLUDE_INSTALL_DIR})
  install(TARGETS sjacert_sjacert EXPORT sjacertTargets)
  install(TARGETS sjacert RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  set(SJACERT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/sjacert)
  install(EXPORT sjacertTargets NAMESPACE sjacert:: DESTINATION ${SJACERT_CMAKE_DIR})
  configure_package_config_file(sjacertConfig.cmake.in ${PROJECT_BINARY_DIR}/sjacertConfig.cmake
                                INSTALL_DESTINATION ${SJACERT_CMAKE_DIR})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/sjacertConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/sjacertConfig.cmake ${PROJECT_BINARY_DIR}/sjacertConfigVersion.cmake
          DESTINATION ${SJACERT_CMAKE_DIR})
endif()

if(SJACERT_BUILD_TESTS)
  find_package(Catch2 2.13 REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SJACERT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests/bench)
endif()

# The Python module (python/): on by default when Python 3 and pybind11 are found.  The
# interpreter is /usr/bin/python3 unless Python3_EXECUTABLE says otherwise (a python3 found
# first on PATH may be another installation than the one pybind11 and NumPy belong to).
if(PROJECT_IS_TOP_LEVEL AND NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  set(PYTHON_EXECUTABLE ${Python3_EXECUTABLE})
  find_package(pybind11 CONFIG QUIET)
endif()
if(Python3_FOUND AND pybind11_FOUND)
  set(_sjacert_python_default ${PROJECT_IS_TOP_LEVEL})
else()
  set(_sjacert_python_default OFF)
endif()
option(SJACERT_PYTHON "Build the Python module sjacert (pybind11)" ${_sjacert_python_default})
message(STATUS "sjacert: Python module ${SJACERT_PYTHON}")
if(SJACERT_PYTHON)
  add_subdirectory(python)
endif()
