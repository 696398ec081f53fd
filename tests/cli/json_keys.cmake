# Every key the README documents for a JSON report is present: runs the command and looks up
# each dotted path of KEYS (e.g. "beta.details.zeta_Nd1.attained_at") with string(JSON).
#   cmake -DEXE=... -DCMD="a;b" -DKEYS="k1;k2.sub" -P json_keys.cmake
set(args ${CMD})
execute_process(COMMAND ${EXE} ${args} OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE code)
if(NOT code MATCHES "^[01]$")
  message(FATAL_ERROR "exit code ${code}: ${err}")
endif()
set(missing "")
foreach(key IN LISTS KEYS)
  string(REPLACE "." ";" path "${key}")
  string(JSON value ERROR_VARIABLE error GET "${out}" ${path})
  if(error)
    list(APPEND missing "${key}")
  endif()
endforeach()
if(missing)
  message(FATAL_ERROR "documented keys missing from the JSON of '${CMD}': ${missing}")
endif()
