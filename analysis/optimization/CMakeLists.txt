# analysis/optimization: gain optimization validated on held-out cases; the worst case found by search.
sjacert_library(optimization FOLDER analysis/optimization
  SOURCES
    falsification.cpp
    gain_cost.cpp
    gain_point_certificate.cpp
    gain_optimization.cpp
  INTERNAL_HEADERS
    gain_constraints.hpp
    gain_point_certificate.hpp
    gain_variables.hpp)
target_link_libraries(sjacert_optimization PUBLIC sjacert::box sjacert::certificate sjacert::simulation PRIVATE fmt::fmt)
