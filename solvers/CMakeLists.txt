add_library(sjacert_solvers
  interval.cpp
  st_decomposition.cpp
  interval_ldu.cpp
  lyapunov.cpp
  matrix_exponential.cpp
  branch_and_bound.cpp
  global_minimize.cpp
  ode.cpp
  parallel_for.cpp
  random_stream.cpp)
add_library(sjacert::solvers ALIAS sjacert_solvers)
target_include_directories(sjacert_solvers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sjacert_solvers PUBLIC Eigen3::Eigen Threads::Threads)
target_link_libraries(sjacert_solvers PRIVATE NLopt::nlopt fmt::fmt)
