# The replay command that montecarlo prints for its worst case reproduces that case: run the
# study on a preset with a layer on top, take the printed command as it stands, run it, and
# compare its tail error with the study's record of the case (bit for bit: the batched kernel
# and the replay perform the same operations).
#   cmake -DEXE=path/to/sjacert -DLAYER=layer.toml -P replay_check.cmake
set(study montecarlo --preset bantam-b33 --config ${LAYER} --cases 4)
execute_process(COMMAND ${EXE} ${study} RESULT_VARIABLE code OUTPUT_VARIABLE text ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "the study failed (${code}): ${err}")
endif()
if(NOT text MATCHES "replay: sjacert simulate([^)]*)\\)")
  message(FATAL_ERROR "no replay command in:\n${text}")
endif()
separate_arguments(replay UNIX_COMMAND "${CMAKE_MATCH_1}")
if(NOT replay MATCHES "--case;([0-9]+)")
  message(FATAL_ERROR "the replay command names no case: ${replay}")
endif()
set(index ${CMAKE_MATCH_1})

execute_process(COMMAND ${EXE} ${study} --json RESULT_VARIABLE code OUTPUT_VARIABLE json ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "the study (--json) failed (${code}): ${err}")
endif()
string(JSON recorded GET "${json}" cases ${index} tail_max_error)

execute_process(COMMAND ${EXE} simulate ${replay} --json RESULT_VARIABLE code OUTPUT_VARIABLE replayed ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "the replay 'simulate ${replay}' failed (${code}): ${err}")
endif()
string(JSON again GET "${replayed}" summary tail_max_error)
if(NOT recorded STREQUAL again)
  message(FATAL_ERROR "case ${index}: the study recorded a tail error of ${recorded}, 'sjacert simulate ${replay}' gives ${again}")
endif()
message(STATUS "case ${index} replayed: tail error ${again}")
