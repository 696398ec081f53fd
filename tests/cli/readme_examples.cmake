# Runs every example line of README.md that starts with "build/sjacert", in order, in a scratch
# directory, and fails when one exits non-zero: README examples must stay true.
#   cmake -DREADME=path -DEXE=path -DWORKDIR=dir [-DSOURCE=repository root] -P readme_examples.cmake
file(REMOVE_RECURSE ${WORKDIR})
file(MAKE_DIRECTORY ${WORKDIR})
file(STRINGS ${README} lines)
set(count 0)
foreach(line IN LISTS lines)
  if(line MATCHES "^build/sjacert ")
    string(REGEX REPLACE "#.*$" "" command "${line}")
    string(REPLACE "build/sjacert" "${EXE}" command "${command}")
    # Files of the source tree (examples/...) are named from the repository's root.
    if(SOURCE)
      string(REPLACE " examples/" " ${SOURCE}/examples/" command "${command}")
    endif()
    execute_process(COMMAND sh -c "set -e; { ${command} ; } > /dev/null"
      WORKING_DIRECTORY ${WORKDIR} RESULT_VARIABLE code ERROR_VARIABLE err)
    if(NOT code EQUAL 0)
      message(FATAL_ERROR "README example failed (exit ${code}): ${line}\n${err}")
    endif()
    math(EXPR count "${count} + 1")
  endif()
endforeach()
if(count EQUAL 0)
  message(FATAL_ERROR "no examples found in ${README}")
endif()
message(STATUS "${count} README examples ran")
