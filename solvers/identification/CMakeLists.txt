sjacert_library(identification_residuals FOLDER solvers/identification
  SOURCES identification_residuals.cpp)
target_link_libraries(sjacert_identification_residuals PUBLIC sjacert::solvers sjacert::model PRIVATE Ceres::ceres)
