# --- the figures as a browser lays them out (issue 11): legends and labels outside the data,
# marker labels beside their lines and crossed by none, no text over another.  Included from
# tests/cli/CMakeLists.txt after review_tests.cmake (uses R and RD, the review outputs).
set(FM ${O}/out_figures_mc)
set(FR ${O}/out_figures_region)
set(FS ${O}/out_figures_mc_sampled)
# More cases than the trace limit: percentile bands, the worst cases and their legend.
sjacert_cli_test(figures_montecarlo_bands CODE 0 ARGS montecarlo --cases 60 --deviation 0.5 --out ${FM} --force
  HAS_FILES out_figures_mc/fig4_error_norm.svg)
# More completed cases than the quantile sample holds (262 on bantam): the note says the quantiles are sampled.
sjacert_cli_test(figures_montecarlo_sampled CODE 0 ARGS montecarlo --cases 300 --out ${FS} --force
  HAS_FILES out_figures_mc_sampled/fig4_error_norm.svg)
# Two marker labels near the right edge ((46) and W thresholds), the legend right and below.
sjacert_cli_test(figures_region CODE 1 ARGS region --ks-scale 1:1e5:3 --directions 2 --out ${FR} --force
  HAS_FILES out_figures_region/region_basin.svg)
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  set(LAYOUT ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/figure_layout_check.py)
  find_program(SJACERT_CHROMIUM NAMES chromium chromium-browser)
  set(chromium ${SJACERT_CHROMIUM})
  if(NOT SJACERT_CHROMIUM)
    set(chromium none)
  endif()
  add_test(NAME cli.figure_layout COMMAND ${LAYOUT} check ${chromium} ${FM} ${FS} ${FR} ${R}/figures ${RD}/figures)
  # The check rejects a text moved into the data, a text put on another and a line through a text.
  add_test(NAME cli.figure_layout_rejects COMMAND ${LAYOUT} selftest ${chromium} ${R}/figures)
  set_tests_properties(cli.figure_layout PROPERTIES
    DEPENDS "cli.figures_montecarlo_bands;cli.figures_montecarlo_sampled;cli.figures_region;cli.review_quick_out;cli.review_diverged"
    LABELS "cli;browser" TIMEOUT 300 SKIP_RETURN_CODE 77)
  set_tests_properties(cli.figure_layout_rejects PROPERTIES DEPENDS cli.review_quick_out LABELS "cli;browser"
    TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
