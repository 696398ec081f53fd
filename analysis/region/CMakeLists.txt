# analysis/region: the attraction region versus k_s: the guard bound, certified radii, the simulated basin.
sjacert_library(region FOLDER analysis/region
  SOURCES
    attraction_region.cpp
    basin.cpp
    guard_bound.cpp
    guard_clip.cpp
    region_sweep.cpp)
target_link_libraries(sjacert_region PUBLIC sjacert::certificate sjacert::simulation PRIVATE fmt::fmt)
