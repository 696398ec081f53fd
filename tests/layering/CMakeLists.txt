# The folders are the architecture: a library sees the headers of the libraries it links and no
# others (sjacert_library's include roots).  Each forbidden include below must fail to compile,
# each allowed one must compile (so that a failure is the include's, not the test's).  The test
# builds one object file through the real target's usage requirements.
function(sjacert_layering name library header expect)
  set(src ${CMAKE_CURRENT_BINARY_DIR}/${name}.cpp)
  file(WRITE ${src} "#include \"${header}\"\nint sjacert_layering_${name}() { return 0; }\n")
  add_library(layering_${name} OBJECT EXCLUDE_FROM_ALL ${src})
  target_link_libraries(layering_${name} PRIVATE ${library})
  add_test(NAME layering.${name} COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target layering_${name})
  set_tests_properties(layering.${name} PROPERTIES LABELS unit RUN_SERIAL TRUE TIMEOUT 120)
  if(expect STREQUAL "FAILS")
    set_tests_properties(layering.${name} PROPERTIES WILL_FAIL TRUE)
  endif()
endfunction()

sjacert_layering(model_sees_solvers sjacert::model "solvers/interval.hpp" FAILS)
sjacert_layering(solvers_sees_model sjacert::solvers "model/scenario.hpp" FAILS)
sjacert_layering(solvers_sees_its_identification_part sjacert::solvers "solvers/identification/identification_residuals.hpp" FAILS)
sjacert_layering(simulation_sees_certificate sjacert::simulation "analysis/certificate/zeta.hpp" FAILS)
sjacert_layering(certificate_sees_box sjacert::certificate "analysis/box/envelope.hpp" FAILS)
sjacert_layering(box_sees_region sjacert::box "analysis/region/basin.hpp" FAILS)
sjacert_layering(region_sees_box sjacert::region "analysis/box/p_star.hpp" FAILS)
sjacert_layering(identification_sees_simulation sjacert::identification "analysis/simulation/simulation.hpp" FAILS)
sjacert_layering(analysis_sees_reports sjacert::analysis "reports/plot.hpp" FAILS)
sjacert_layering(reports_sees_cli sjacert::reports "cli/common.hpp" FAILS)
# Controls: includes the graph allows.
sjacert_layering(box_sees_certificate sjacert::box "analysis/certificate/zeta.hpp" COMPILES)
sjacert_layering(identification_sees_its_residuals sjacert::identification_residuals "solvers/identification/identification_residuals.hpp" COMPILES)
sjacert_layering(reports_sees_review sjacert::reports "analysis/review/review.hpp" COMPILES)
