# The command-line layer: not part of the installed library (only the executable is).
add_library(sjacert_cli STATIC
  cmd_certify.cpp
  cmd_envelope.cpp
  cmd_design.cpp
  cmd_region.cpp
  cmd_optimize.cpp
  common.cpp
  numbers.cpp
  usage.cpp
  work.cpp
  cmd_analyze.cpp
  cmd_scenario.cpp
  cmd_simulate.cpp
  cmd_identify.cpp
  cmd_review.cpp)
add_library(sjacert::cli ALIAS sjacert_cli)
target_include_directories(sjacert_cli PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(sjacert_cli PUBLIC sjacert::reports CLI11::CLI11 PRIVATE fmt::fmt)

add_executable(sjacert main.cpp)
target_link_libraries(sjacert PRIVATE sjacert::cli)
