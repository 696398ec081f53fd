# Embed every preset TOML file as a string constant.
set(SJACERT_PRESETS bantam bantam-b33)
set(_preset_entries "")
foreach(preset IN LISTS SJACERT_PRESETS)
  set(_file ${CMAKE_CURRENT_SOURCE_DIR}/presets/${preset}.toml)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_file})
  file(READ ${_file} _text)
  string(APPEND _preset_entries "    {\"${preset}\", R\"sjacert_preset(${_text})sjacert_preset\"},\n")
endforeach()
configure_file(presets_data.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/presets_data.cpp @ONLY)

sjacert_library(model FOLDER model
  SOURCES
    gust.cpp
    reference.cpp
    allocation.cpp
    state_order.cpp
    presets.cpp
    run_settings.cpp
    scenario_reader.cpp
    scenario_validation.cpp
    scenario_writer.cpp
    toml_reader.cpp
    edit_distance.cpp
    validation.cpp
    number_text.cpp
    csv_table.cpp
    bench_data.cpp
    flight_log.cpp
    sha256.cpp
    array_file.cpp
    settings.cpp
    scenario_template.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/presets_data.cpp
  INTERNAL_HEADERS toml_reader.hpp)
target_link_libraries(sjacert_model PUBLIC Eigen3::Eigen PRIVATE tomlplusplus::tomlplusplus fmt::fmt PkgConfig::LIBZIP PkgConfig::MATIO)
