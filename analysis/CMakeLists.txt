add_library(sjacert_analysis
  envelope.cpp
  fast_zeta.cpp
  design.cpp
  closed_loop.cpp
  dominance.cpp
  parameter_point.cpp
  disturbance_bounds.cpp
  gain_conditions.cpp
  point_evaluator.cpp
  certification.cpp
  simulation.cpp
  monte_carlo.cpp
  bench_identification.cpp
  flight_identification.cpp
  identified_box.cpp
  bench_data_generator.cpp)
add_library(sjacert::analysis ALIAS sjacert_analysis)
target_include_directories(sjacert_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sjacert_analysis PUBLIC sjacert::model sjacert::solvers PRIVATE fmt::fmt Threads::Threads)
