include(Catch)

# One Catch2 main shared by every test executable.
add_library(sjacert_catch_main OBJECT support/catch_main.cpp)
target_link_libraries(sjacert_catch_main PUBLIC Catch2::Catch2)

add_library(sjacert_test_support INTERFACE)
target_include_directories(sjacert_test_support INTERFACE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sjacert_test_support INTERFACE fmt::fmt)

# sjacert_add_test(NAME source... [LIBS lib...]): a Catch2 executable registered with ctest,
# test by test (catch_discover_tests), label "unit" (or LABEL), with a timeout; a test case without
# assertions fails (--warn NoAssertions).  `ctest -L unit` runs the unit tests only.
set(SJACERT_UNIT_TEST_TIMEOUT 300 CACHE STRING "Timeout of one unit test case, s")
function(sjacert_add_test name)
  cmake_parse_arguments(ARG "" "LABEL" "LIBS" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS} $<TARGET_OBJECTS:sjacert_catch_main>)
  if(ARG_LABEL STREQUAL "unit")
    set_property(GLOBAL APPEND PROPERTY SJACERT_UNIT_TEST_TARGETS ${name})
  endif()
  target_link_libraries(${name} PRIVATE Catch2::Catch2 sjacert_test_support ${ARG_LIBS})
  catch_discover_tests(${name} EXTRA_ARGS --warn NoAssertions
                       PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${SJACERT_UNIT_TEST_TIMEOUT})
endfunction()

# --- model ---
sjacert_add_test(test_model model/test_sja_actuator.cpp model/test_gust.cpp model/test_reference.cpp
  model/test_scenario_io.cpp LIBS sjacert::model sjacert::solvers)
# Array files: the test writes each format with its own library (matio, libzip).
sjacert_add_test(test_array_file model/test_array_file.cpp LIBS sjacert::model PkgConfig::MATIO PkgConfig::LIBZIP)
# The settings description against the reader, the writer, the validation and the README.
sjacert_add_test(test_settings model/test_settings.cpp LIBS sjacert::model tomlplusplus::tomlplusplus fmt::fmt)
target_compile_definitions(test_settings PRIVATE SJACERT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# --- solvers ---
sjacert_add_test(test_solvers solvers/test_ode.cpp solvers/test_matrix_exponential.cpp solvers/test_lyapunov.cpp
  solvers/test_trust_region.cpp
  solvers/test_exponential_integrator.cpp solvers/test_option_validation.cpp
  LIBS sjacert::solvers)
sjacert_add_test(test_st_decomposition solvers/test_st_decomposition.cpp LIBS sjacert::solvers)
sjacert_add_test(test_interval solvers/test_interval.cpp solvers/test_interval_ldu.cpp solvers/test_interval_ldu_affine.cpp
  solvers/test_branch_and_bound.cpp solvers/test_global_minimize.cpp LIBS sjacert::solvers)
# --- analysis ---
sjacert_add_test(test_analysis analysis/test_simulation.cpp analysis/test_monte_carlo.cpp
  analysis/test_step_stability.cpp analysis/test_exponential_simulation.cpp analysis/test_physical_limits.cpp
  analysis/test_loop_margins.cpp analysis/test_sampled_data.cpp LIBS sjacert::analysis)
sjacert_add_test(test_batch_simulation analysis/test_batch_simulation.cpp LIBS sjacert::analysis fmt::fmt)
# Allocation counting replaces the global operator new: a separate executable.
sjacert_add_test(test_no_allocation analysis/test_no_allocation.cpp analysis/test_point_no_allocation.cpp
  analysis/test_envelope_no_allocation.cpp support/allocation_counter.cpp LIBS sjacert::analysis)
sjacert_add_test(test_certification analysis/test_certification.cpp analysis/test_zeta.cpp analysis/test_enum_names.cpp
  analysis/test_prepared_scenario.cpp
  analysis/test_gain_conditions.cpp LIBS sjacert::analysis)
sjacert_add_test(test_envelope analysis/test_envelope.cpp analysis/test_design.cpp analysis/test_state_order.cpp
  analysis/test_options_validation.cpp
  LIBS sjacert::analysis)
sjacert_add_test(test_region analysis/test_attraction_region.cpp analysis/test_basin.cpp
  LIBS sjacert::analysis fmt::fmt)
sjacert_add_test(test_gain_optimization analysis/test_gain_optimization.cpp analysis/test_falsification.cpp
  LIBS sjacert::reports)
sjacert_add_test(test_failure_probability analysis/test_failure_probability.cpp LIBS sjacert::analysis)
sjacert_add_test(test_distributed analysis/test_distributed.cpp LIBS sjacert::analysis)
# --- the claims suite: every printed claim against an independent method over random
#     scenarios (label "claims"; the README's test command runs it, the sanitizer build does not)
sjacert_add_test(test_claims claims/test_claims.cpp LABEL claims LIBS sjacert::analysis)
# --- reports ---
sjacert_add_test(test_certificate reports/test_certificate.cpp analysis/test_review.cpp analysis/test_bottom_line.cpp
  LIBS sjacert::reports)
sjacert_add_test(test_shard_file reports/test_shard_file.cpp reports/test_number_format.cpp reports/test_simulation_figures.cpp
  LIBS sjacert::reports)
# --- command line: its streamed outputs, then the exit codes and messages of the real binary ---
sjacert_add_test(test_cli_outputs cli/test_output_streams.cpp cli/test_setting_flags.cpp LIBS sjacert::cli)
add_subdirectory(cli)
# --- identification (issue 10) ---
sjacert_add_test(test_identification_solvers solvers/test_student_t.cpp solvers/test_least_squares.cpp
  solvers/test_identification_residuals.cpp solvers/test_residual_whiteness.cpp
  LIBS sjacert::solvers sjacert::identification_residuals)
sjacert_add_test(test_identification_model model/test_csv_table.cpp LIBS sjacert::model)
sjacert_add_test(test_identification analysis/test_bench_identification.cpp analysis/test_flight_identification.cpp
  analysis/test_identified_box.cpp LIBS sjacert::reports tomlplusplus::tomlplusplus)
# --- the include graph: forbidden includes fail to compile
add_subdirectory(layering)
# --- fuzz harnesses: the regression replay (and the libFuzzer targets with -DSJACERT_FUZZ=ON)
add_subdirectory(fuzz)
# `cmake --build B --target unit_tests` builds what `ctest -L unit` runs and nothing else (the
# sanitizer build of .ci/sanitize).
get_property(_unit_targets GLOBAL PROPERTY SJACERT_UNIT_TEST_TARGETS)
add_custom_target(unit_tests)
add_dependencies(unit_tests ${_unit_targets} replay_regressions)
# --- the installed package: install into the build tree and build examples/consumer against it
if(SJACERT_INSTALL)
  add_subdirectory(package)
endif()
