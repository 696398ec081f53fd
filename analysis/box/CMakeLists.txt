# analysis/box: the conditions over the parameter box: interval bounders, the box verdict, p*, the envelope, designs.
sjacert_library(box FOLDER analysis/box
  SOURCES
    box_analysis.cpp
    box_verification.cpp
    certify_box.cpp
    design.cpp
    envelope.cpp
    envelope_sweep.cpp
    p_star.cpp
    parameter_box.cpp
    rigorous_bounders.cpp)
target_link_libraries(sjacert_box PUBLIC sjacert::certificate sjacert::simulation PRIVATE fmt::fmt)
