# Shared by the multi-step CLI scripts (box_roundtrip.cmake, design_roundtrip.cmake): a fresh
# WORKDIR, and run(expected_codes args...), which runs ${EXE} there, fails unless its exit code
# is one of expected_codes, and leaves its stdout in `out`.
file(REMOVE_RECURSE ${WORKDIR})
file(MAKE_DIRECTORY ${WORKDIR})
function(run expected_codes)
  execute_process(COMMAND ${EXE} ${ARGN} WORKING_DIRECTORY ${WORKDIR}
    RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT code IN_LIST expected_codes)
    message(FATAL_ERROR "${ARGN}: exit ${code}, expected one of ${expected_codes}\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()
