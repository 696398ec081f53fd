# Runs the sjacert binary and checks its exit code, stderr and files.
#   cmake -DCMD="<args separated by ;>" -DEXE=path -DCODE=2 [-DSTDERR=regex] [-DSTDOUT=regex]
#         [-DNO_DIR=path] [-DHAS_FILES="a;b"] [-DWORKDIR=dir] -P expect.cmake
# NO_DIR: a directory that must not exist afterwards (no partial output on failure).
# HAS_FILES: files (relative to WORKDIR) that must exist afterwards.
# LACKS_FILES: files (relative to WORKDIR) that must not exist afterwards.
# KILL_AFTER: seconds after which the program is stopped (CODE "timeout": it was still running),
#   to check what a long run says before it starts.
if(NOT WORKDIR)
  set(WORKDIR ${CMAKE_CURRENT_BINARY_DIR})
endif()
if(NO_DIR)
  file(REMOVE_RECURSE ${NO_DIR})
endif()
set(timeout_args)
if(KILL_AFTER)
  set(timeout_args TIMEOUT ${KILL_AFTER})
endif()
execute_process(COMMAND ${EXE} ${CMD}
  WORKING_DIRECTORY ${WORKDIR} ${timeout_args}
  RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(KILL_AFTER AND code MATCHES "timeout")
  set(code timeout)
endif()
if(NOT code STREQUAL CODE)
  message(FATAL_ERROR "exit code ${code}, expected ${CODE}\nstdout: ${out}\nstderr: ${err}")
endif()
if(STDERR)
  if(NOT err MATCHES "${STDERR}")
    message(FATAL_ERROR "stderr does not match '${STDERR}':\n${err}")
  endif()
  # Errors are one line.
  string(STRIP "${err}" stripped)
  if(stripped MATCHES "\n")
    message(FATAL_ERROR "stderr is more than one line:\n${err}")
  endif()
endif()
if(STDOUT AND NOT out MATCHES "${STDOUT}")
  message(FATAL_ERROR "stdout does not match '${STDOUT}':\n${out}")
endif()
if(NO_DIR AND EXISTS ${NO_DIR})
  message(FATAL_ERROR "output directory ${NO_DIR} was created on failure")
endif()
foreach(f IN LISTS LACKS_FILES)
  if(EXISTS ${WORKDIR}/${f})
    message(FATAL_ERROR "file ${f} should not exist")
  endif()
endforeach()
foreach(f IN LISTS HAS_FILES)
  if(NOT EXISTS ${WORKDIR}/${f})
    message(FATAL_ERROR "expected output file ${f} is missing")
  endif()
endforeach()
