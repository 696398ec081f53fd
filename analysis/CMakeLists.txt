add_library(sjacert_analysis
  parameter_box.cpp
  rigorous_bounders.cpp
  box_verification.cpp
  p_star.cpp
  box_analysis.cpp
  envelope_sweep.cpp
  envelope.cpp
  design.cpp
  closed_loop.cpp
  dominance.cpp
  parameter_point.cpp
  disturbance_model.cpp
  disturbance_sampling.cpp
  zeta.cpp
  gain_conditions.cpp
  point_evaluator.cpp
  certification.cpp
  simulation.cpp
  monte_carlo.cpp)
add_library(sjacert::analysis ALIAS sjacert_analysis)
target_include_directories(sjacert_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sjacert_analysis PUBLIC sjacert::model sjacert::solvers PRIVATE fmt::fmt Threads::Threads)
