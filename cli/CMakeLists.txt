# The command-line layer: not part of the installed library (only the executable is).
add_library(sjacert_cli STATIC
  cmd_certify.cpp
  cmd_envelope.cpp
  cmd_design.cpp
  cmd_region.cpp
  cmd_optimize.cpp
  cmd_falsify.cpp
  cmd_margins.cpp
  cmd_robustness.cpp
  common.cpp
  numbers.cpp
  setting_options.cpp
  usage.cpp
  work.cpp
  cmd_analyze.cpp
  cmd_scenario.cpp
  cmd_simulate.cpp
  cmd_identify.cpp
  cmd_review.cpp)
add_library(sjacert::cli ALIAS sjacert_cli)
# The include root of cli/ (as sjacert_library makes them): its own headers only.
set(_cli_root ${PROJECT_BINARY_DIR}/include_roots/cli)
file(MAKE_DIRECTORY ${_cli_root}/cli)
file(GLOB _cli_headers CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
foreach(h IN LISTS _cli_headers)
  if(NOT EXISTS ${_cli_root}/cli/${h})
    file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/${h} ${_cli_root}/cli/${h} SYMBOLIC)
  endif()
endforeach()
target_include_directories(sjacert_cli PUBLIC $<BUILD_INTERFACE:${_cli_root}>)
target_link_libraries(sjacert_cli PUBLIC sjacert::reports CLI11::CLI11 PRIVATE fmt::fmt)

add_executable(sjacert main.cpp)
target_link_libraries(sjacert PRIVATE sjacert::cli)
