sjacert_library(solvers
  SOURCES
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
target_link_libraries(sjacert_solvers PUBLIC Eigen3::Eigen Threads::Threads PRIVATE NLopt::nlopt Ceres::ceres fmt::fmt)
