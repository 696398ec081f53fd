add_library(sjacert_solvers
  interval.cpp
  st_decomposition.cpp
  interval_ldu.cpp
  branch_and_bound.cpp
  global_minimize.cpp
  ode.cpp
  parallel_for.cpp
  random_stream.cpp
  student_t.cpp
  least_squares.cpp
  identification_residuals.cpp)
add_library(sjacert::solvers ALIAS sjacert_solvers)
target_include_directories(sjacert_solvers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sjacert_solvers PUBLIC Eigen3::Eigen Threads::Threads)
target_link_libraries(sjacert_solvers PRIVATE NLopt::nlopt Ceres::ceres fmt::fmt)
