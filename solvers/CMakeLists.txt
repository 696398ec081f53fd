sjacert_library(solvers FOLDER solvers
  SOURCES
    interval.cpp
    st_decomposition.cpp
    interval_ldu.cpp
    interval_ldu_affine.cpp
    lyapunov.cpp
    matrix_exponential.cpp
    exponential_integrator.cpp
    branch_and_bound.cpp
    global_minimize.cpp
    trust_region.cpp
    ode.cpp
    parallel_for.cpp
    distributed.cpp
    random_stream.cpp
    student_t.cpp
    least_squares.cpp

    residual_whiteness.cpp
  INTERNAL_HEADERS option_check.hpp)
target_link_libraries(sjacert_solvers PUBLIC Eigen3::Eigen Threads::Threads PRIVATE NLopt::nlopt Ceres::ceres fmt::fmt)
# The RK4 stepper is the reference for the batched kernel (analysis/simulation/batch_kernel_impl.hpp),
# which does not fuse multiply-adds; neither may the steppers (RK4, and ETD2RK for its exponential mode).
set_source_files_properties(ode.cpp exponential_integrator.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
if(SJACERT_WITH_MPI)
  target_link_libraries(sjacert_solvers PRIVATE MPI::MPI_CXX)
  set_source_files_properties(distributed.cpp PROPERTIES COMPILE_DEFINITIONS SJACERT_HAVE_MPI)
endif()

# The residual blocks of the SJA identification instantiate model/'s dependency-free templates
# (the SJA curve (2), the sampled plant) with Ceres' automatic differentiation: the one place
# where solvers/ uses model/, so a library of its own that declares it.
add_subdirectory(identification)
