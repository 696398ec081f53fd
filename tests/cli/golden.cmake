# Golden-file test of a report: runs one command and compares its standard output with a file
# kept in tests/golden/, so that any change of a report shows up as a failing test with a diff.
# Lines that name the build (version, commit), a time or the thread count are dropped, a thread
# count inside a line is written <n>, and the path of the golden directory is written <tests/golden>.
#   cmake -DEXE=... -DCMD="a;b" -DGOLDEN=file -DACTUAL=file [-DJSON_NULL="a.b;c"] -P golden.cmake
# JSON_NULL: members of a JSON document on standard output (dotted paths) set to null first, for
# what names the machine and the moment rather than the result (a certificate's environment).
# With the environment variable SJACERT_UPDATE_GOLDEN=1 the golden file is rewritten instead
# (review the diff before committing it).
set(args ${CMD})
execute_process(COMMAND ${EXE} ${args} OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE code)
if(NOT code MATCHES "^[01]$")
  message(FATAL_ERROR "exit code ${code}: ${err}")
endif()
foreach(path IN LISTS JSON_NULL)
  string(REPLACE "." ";" members "${path}")
  string(JSON present ERROR_VARIABLE missing GET "${out}" ${members})
  if(NOT missing)
    string(JSON out SET "${out}" ${members} "null")
  endif()
endforeach()
string(REGEX REPLACE "[^\n]*(\"version\"|\"commit\"|\"git\"|seconds|elapsed|threads|sjacert [0-9]+\\.[0-9]+\\.[0-9]+)[^\n]*\n" "" out "${out}")
# A line that also carries results names the thread count in passing: "2 thread(s)".
string(REGEX REPLACE "[0-9]+ thread\\(s\\)" "<n> thread(s)" out "${out}")
# The scenario's path appears in "box from" and "source": the checkout's location is not part of
# the report.
get_filename_component(golden_dir ${GOLDEN} DIRECTORY)
string(REPLACE "${golden_dir}" "<tests/golden>" out "${out}")
if("$ENV{SJACERT_UPDATE_GOLDEN}" STREQUAL "1")
  file(WRITE ${GOLDEN} "${out}")
  message(STATUS "rewrote ${GOLDEN}")
  return()
endif()
file(READ ${GOLDEN} expected)
if(NOT out STREQUAL expected)
  file(WRITE ${ACTUAL} "${out}")
  message(FATAL_ERROR "the report differs from ${GOLDEN}:\n  diff ${GOLDEN} ${ACTUAL}\n"
                      "(if the change is intended: SJACERT_UPDATE_GOLDEN=1 ctest -R golden, and review the diff)")
endif()
