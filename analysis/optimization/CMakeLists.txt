# analysis/optimization: gain optimization validated on held-out cases.
sjacert_library(optimization FOLDER analysis/optimization
  SOURCES
    gain_cost.cpp
    gain_optimization.cpp)
target_link_libraries(sjacert_optimization PUBLIC sjacert::box sjacert::certificate sjacert::simulation PRIVATE fmt::fmt)
