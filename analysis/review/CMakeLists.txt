# analysis/review: the design review: every stage on one scenario and its verdicts.
sjacert_library(review FOLDER analysis/review
  SOURCES
    bottom_line.cpp
    review.cpp
    review_verdicts.cpp)
target_link_libraries(sjacert_review PUBLIC sjacert::certificate sjacert::simulation sjacert::box sjacert::region sjacert::optimization PRIVATE fmt::fmt)
