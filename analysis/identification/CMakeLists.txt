# analysis/identification: SJA parameter identification from bench data and flight logs, the box it gives.
sjacert_library(identification FOLDER analysis/identification
  SOURCES
    bench_data_generator.cpp
    bench_identification.cpp
    flight_identification.cpp
    identified_box.cpp)
target_link_libraries(sjacert_identification PUBLIC sjacert::model sjacert::solvers PRIVATE fmt::fmt sjacert::identification_residuals)
