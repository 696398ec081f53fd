add_library(sjacert_reports
  envelope_report.cpp
  json_util.cpp
  certification_report.cpp
  plot.cpp
  simulation_figures.cpp
  simulation_report.cpp
  identification_report.cpp)
add_library(sjacert::reports ALIAS sjacert_reports)
target_include_directories(sjacert_reports PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sjacert_reports
  PUBLIC sjacert::analysis nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt PkgConfig::PLPLOT)
