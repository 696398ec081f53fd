# The box written by `identify --box-out` round-trips through `--config`:
#   bench-data -> identify --box-out box.toml -> show-config / certify --preset bantam --config box.toml
# checks that show-config carries the identified estimates and asymmetric deviations to full
# precision, and that certify accepts the box (exit 0 or 1, a verdict, never 2) and names its source.
#   cmake -DEXE=path -DWORKDIR=dir [-DCERTIFY_NAMES_SOURCE=ON] -P box_roundtrip.cmake
cmake_minimum_required(VERSION 3.25)
include(${CMAKE_CURRENT_LIST_DIR}/run_steps.cmake)
run("0" bench-data --seed 3 --out bench.csv)
run("0" identify --bench bench.csv --box-out box.toml)
file(READ ${WORKDIR}/box.toml box)
run("0" show-config --preset bantam --config box.toml)
set(resolved "${out}")
foreach(key theta1_hat theta2_hat theta1_deviation_minus theta1_deviation_plus theta2_deviation_minus
            theta2_deviation_plus)
  # The first entry of each array, to 12 significant digits, must survive the round trip.
  string(REGEX MATCH "\n${key} = \\[([-0-9.e+]+)" _ "${box}")
  set(written "${CMAKE_MATCH_1}")
  string(SUBSTRING "${written}" 0 13 prefix)
  string(REGEX MATCH "${key} = \\[ *([-0-9.e+]+)" _ "${resolved}")
  string(SUBSTRING "${CMAKE_MATCH_1}" 0 13 resolved_prefix)
  if(NOT written OR NOT prefix STREQUAL resolved_prefix)
    message(FATAL_ERROR "${key}: box has '${written}', show-config has '${CMAKE_MATCH_1}'\n${resolved}")
  endif()
endforeach()
run("0;1" certify --preset bantam --config box.toml)
if(CERTIFY_NAMES_SOURCE AND NOT out MATCHES "identify --bench bench.csv")
  message(FATAL_ERROR "certify does not name where the box came from:\n${out}")
endif()
