# The version header: the project version and the commit of the checkout being built.
find_package(Git QUIET)
set(SJACERT_GIT_COMMIT unknown)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --abbrev=12
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE _commit
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _git_result)
  if(_git_result EQUAL 0 AND _commit)
    set(SJACERT_GIT_COMMIT ${_commit})
  endif()
endif()
configure_file(version.hpp.in ${PROJECT_BINARY_DIR}/generated/reports/version.hpp @ONLY)

sjacert_library(reports FOLDER reports
  SOURCES
    envelope_report.cpp
    falsification_report.cpp
    margins_report.cpp
    robustness_report.cpp
    region_report.cpp
    gain_optimization_report.cpp
    json_util.cpp
    number_format.cpp
    state_order_report.cpp
    certification_report.cpp
    plot.cpp
    plot_decimation.cpp
    plot_labels.cpp

    shard_file.cpp
    certificate.cpp
    certificate_verify.cpp
    sampled_fields.cpp
    review_report.cpp
    review_html_format.cpp
    review_html_sections.cpp
    review_html_stages.cpp
    simulation_figures.cpp
    monte_carlo_figures.cpp
    simulation_report.cpp
    identification_report.cpp
  INTERNAL_HEADERS
    number_format.hpp
    sampled_fields.hpp
    plot_labels.hpp
    review_html_parts.hpp
    figure_views.hpp)
target_include_directories(sjacert_reports PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
if(SJACERT_INSTALL)
  install(FILES ${PROJECT_BINARY_DIR}/generated/reports/version.hpp DESTINATION ${SJACERT_INCLUDE_INSTALL_DIR}/reports)
endif()
target_link_libraries(sjacert_reports
  PUBLIC sjacert::analysis nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt PkgConfig::PLPLOT)
