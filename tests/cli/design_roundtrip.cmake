# design --out writes a complete scenario with which certify reproduces design's p*:
#   design --out DIR  ->  DIR/scenario.toml, DIR/design.json
#   certify --config DIR/scenario.toml --json
# compares best_p_star of design.json with p_star of certify, each computed by its own command
# (the same double prints as the same JSON text), and checks that the order and K are written.
#   cmake -DEXE=path -DWORKDIR=dir -P design_roundtrip.cmake
cmake_minimum_required(VERSION 3.25)
include(${CMAKE_CURRENT_LIST_DIR}/run_steps.cmake)
run("0" design --no-validate --evaluations 120 --threads 2 --out out)
foreach(f scenario.toml design.json)
  if(NOT EXISTS ${WORKDIR}/out/${f})
    message(FATAL_ERROR "design --out did not write ${f}")
  endif()
endforeach()
file(READ ${WORKDIR}/out/design.json design)
string(JSON design_p_star GET "${design}" best_p_star)
string(JSON kind GET "${design}" best kind)
file(READ ${WORKDIR}/out/scenario.toml scenario)
if(NOT scenario MATCHES "\nstate_order = \\[[0-9, ]+\\]\n" OR NOT scenario MATCHES "\nallocation = \\[\\[")
  message(FATAL_ERROR "scenario.toml lacks controller.state_order or controller.allocation:\n${scenario}")
endif()
# The written file is a whole configuration: certify reads it alone.
run("0;1" certify --config out/scenario.toml --json)
string(JSON certify_p_star GET "${out}" p_star)
if(NOT design_p_star STREQUAL certify_p_star)
  message(FATAL_ERROR "design reported p* = ${design_p_star} (${kind}); certify of its scenario.toml gives ${certify_p_star}")
endif()
message(STATUS "design p* = certify p* = ${design_p_star} (${kind})")
