add_library(sjacert_analysis
  closed_loop.cpp
  simulation.cpp
  monte_carlo.cpp)
add_library(sjacert::analysis ALIAS sjacert_analysis)
target_include_directories(sjacert_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sjacert_analysis PUBLIC sjacert::model sjacert::solvers PRIVATE fmt::fmt Threads::Threads)
