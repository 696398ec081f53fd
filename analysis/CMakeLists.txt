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
  monte_carlo.cpp)
add_library(sjacert::analysis ALIAS sjacert_analysis)
target_include_directories(sjacert_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sjacert_analysis PUBLIC sjacert::model sjacert::solvers PRIVATE fmt::fmt Threads::Threads)

# simulate() is the reference of the batched kernel, which never fuses multiply-adds (GCC
# contracts a*b + c into an FMA whenever the target has one, -std=c++20 or not): neither may
# the scalar path, so that both perform exactly the same operations.
set(SJACERT_NO_CONTRACT -ffp-contract=off)
set_source_files_properties(closed_loop.cpp simulation.cpp PROPERTIES COMPILE_OPTIONS "${SJACERT_NO_CONTRACT}")
