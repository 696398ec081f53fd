# analysis/: one library per capability, following its dependency graph (README "Layout"):
#   simulation, certificate          -> model, solvers
#   box, region                      -> certificate, simulation
#   optimization                     -> box, certificate, simulation
#   identification                   -> model, solvers (and solvers/identification)
#   review                           -> every other one but identification
add_subdirectory(simulation)
add_subdirectory(certificate)
add_subdirectory(box)
add_subdirectory(region)
add_subdirectory(optimization)
add_subdirectory(identification)
add_subdirectory(review)

# sjacert::analysis: every capability library (for users of the whole layer).
add_library(sjacert_analysis INTERFACE)
add_library(sjacert::analysis ALIAS sjacert_analysis)
set_target_properties(sjacert_analysis PROPERTIES EXPORT_NAME analysis)
target_link_libraries(sjacert_analysis INTERFACE sjacert::simulation sjacert::certificate sjacert::box sjacert::region
                                                 sjacert::optimization sjacert::identification sjacert::review)
if(SJACERT_INSTALL)
  install(TARGETS sjacert_analysis EXPORT sjacertTargets)
endif()
