sjacert_library(solvers
  SOURCES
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
target_link_libraries(sjacert_solvers PUBLIC Eigen3::Eigen Threads::Threads PRIVATE NLopt::nlopt fmt::fmt)
