# Fuzzing.  The harnesses (harness.hpp) are built into
#  - replay_regressions, in every build: a ctest replays the seed corpus and every input a
#    fuzzer ever crashed on (tests/fuzz/regressions/), so each stays a regression test;
#  - the libFuzzer targets, with clang and -DSJACERT_FUZZ=ON (see README, "Fuzzing").
add_library(sjacert_fuzz_harness STATIC scenario_loader_harness.cpp csv_readers_harness.cpp
  shard_reader_harness.cpp
  certificate_reader_harness.cpp)
target_include_directories(sjacert_fuzz_harness PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(sjacert_fuzz_harness PUBLIC sjacert::model)
target_link_libraries(sjacert_fuzz_harness PUBLIC sjacert::reports)  # the shard and certificate readers

# The seed corpus: the embedded presets, copied at configure time, and the regression inputs.
set(SJACERT_FUZZ_CORPUS ${CMAKE_CURRENT_BINARY_DIR}/corpus/scenario_loader)
file(MAKE_DIRECTORY ${SJACERT_FUZZ_CORPUS})
file(GLOB _presets ${PROJECT_SOURCE_DIR}/model/presets/*.toml)
file(COPY ${_presets} DESTINATION ${SJACERT_FUZZ_CORPUS})

add_executable(replay_regressions replay_regressions.cpp)
target_link_libraries(replay_regressions PRIVATE sjacert_fuzz_harness)
add_test(NAME fuzz.scenario_loader_regressions
         COMMAND replay_regressions scenario_loader ${SJACERT_FUZZ_CORPUS} ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
set_tests_properties(fuzz.scenario_loader_regressions PROPERTIES LABELS unit TIMEOUT 120)
# The CSV readers: a bench file and a flight log as seeds (tests/fuzz/corpus/csv_readers/).
add_test(NAME fuzz.csv_readers_regressions
         COMMAND replay_regressions csv_readers ${CMAKE_CURRENT_SOURCE_DIR}/corpus/csv_readers)
set_tests_properties(fuzz.csv_readers_regressions PROPERTIES LABELS unit TIMEOUT 120)
# The shard reader of `merge`: a shard file of a one-state scenario (tests/fuzz/corpus/shard_reader/).
add_test(NAME fuzz.shard_reader_regressions
         COMMAND replay_regressions shard_reader ${CMAKE_CURRENT_SOURCE_DIR}/corpus/shard_reader)
set_tests_properties(fuzz.shard_reader_regressions PROPERTIES LABELS unit TIMEOUT 120)
# The certificate reader of `review --verify`: small certificates (tests/fuzz/corpus/certificate_reader/).
add_test(NAME fuzz.certificate_reader_regressions
         COMMAND replay_regressions certificate_reader ${CMAKE_CURRENT_SOURCE_DIR}/corpus/certificate_reader)
set_tests_properties(fuzz.certificate_reader_regressions PROPERTIES LABELS unit TIMEOUT 120)

if(SJACERT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SJACERT_FUZZ needs clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_executable(fuzz_scenario_loader fuzz_scenario_loader.cpp)
  target_link_libraries(fuzz_scenario_loader PRIVATE sjacert_fuzz_harness)
  target_compile_options(fuzz_scenario_loader PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_scenario_loader PRIVATE -fsanitize=fuzzer)
  add_executable(fuzz_csv_readers fuzz_csv_readers.cpp)
  target_link_libraries(fuzz_csv_readers PRIVATE sjacert_fuzz_harness)
  target_compile_options(fuzz_csv_readers PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_csv_readers PRIVATE -fsanitize=fuzzer)
  foreach(target fuzz_shard_reader fuzz_certificate_reader)
    add_executable(${target} ${target}.cpp)
    target_link_libraries(${target} PRIVATE sjacert_fuzz_harness)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
