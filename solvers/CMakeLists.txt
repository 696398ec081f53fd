add_library(sjacert_solvers
  ode.cpp)
add_library(sjacert::solvers ALIAS sjacert_solvers)
target_include_directories(sjacert_solvers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sjacert_solvers PUBLIC Eigen3::Eigen)
