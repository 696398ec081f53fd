sjacert_library(analysis
  SOURCES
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
    step_stability.cpp
    failure_probability.cpp
    review.cpp)
target_link_libraries(sjacert_analysis PUBLIC sjacert::model sjacert::solvers PRIVATE fmt::fmt)
