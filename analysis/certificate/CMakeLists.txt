# analysis/certificate: the point conditions: X = Omega K, S*T, dominance (21), zeta (24), beta (33), (46) and W.
sjacert_library(certificate FOLDER analysis/certificate
  SOURCES
    certification.cpp
    disturbance_model.cpp
    disturbance_sampling.cpp
    dominance.cpp
    gain_conditions.cpp
    parameter_point.cpp
    point_certificate.cpp
    point_evaluator.cpp
    prepared_scenario.cpp
    zeta.cpp)
target_link_libraries(sjacert_certificate PUBLIC sjacert::model sjacert::solvers PRIVATE fmt::fmt)
