# --- review (issue 11): the design review, its report and certificate, and --verify.
# Included from tests/cli/CMakeLists.txt (uses sjacert_cli_test, D and O from there).
# bantam fails some conditions (the beta bound, (46)), so a review of it exits 1.
set(R ${O}/out_review)
sjacert_cli_test(review_quick_out CODE 1 ARGS review --quick --out ${R} --force
  STDOUT "Design review of 'bantam' \\(quick\\).*report: .*report.html"
  HAS_FILES out_review/report.html out_review/certificate.json out_review/figures/envelope_epsilon.svg
            out_review/figures/fig4_error_norm.svg out_review/data/summary.csv out_review/data/montecarlo_cases.csv)
sjacert_cli_test(review_json CODE 1 ARGS review --quick --json
  STDOUT "\"format\": \"sjacert-review-certificate\".*\"summary\"")
sjacert_cli_test(review_bad_input CODE 2 ARGS review --quick --config ${D}/malformed.toml --out ${O}/out_review_bad
  STDERR "malformed.toml:[0-9]+:[0-9]+: malformed TOML" NO_DIR ${O}/out_review_bad)
sjacert_cli_test(review_refuses_nonempty CODE 2 ARGS review --quick --out ${R} STDERR "non-empty directory")
sjacert_cli_test(review_cannot_write CODE 3 ARGS review --quick --out ${D}/a_file/out STDERR "cannot write output")
sjacert_cli_test(review_verify_missing CODE 2 ARGS review --verify ${D}/does-not-exist.json STDERR "does-not-exist.json")
file(WRITE ${SJACERT_CLI_DATA}/not_a_certificate.json "{\"format\": \"something else\"}\n")
sjacert_cli_test(review_verify_not_certificate CODE 2 ARGS review --verify ${D}/not_a_certificate.json
  STDERR "not_a_certificate.json")
sjacert_cli_test(review_verify_fresh CODE 0 ARGS review --verify ${R}/certificate.json STDOUT "reproduced")
# A diverged Monte Carlo study (the paper's mu1 sign) renders as such.
set(RD ${O}/out_review_diverged)
sjacert_cli_test(review_diverged CODE 1 ARGS review --quick --config ${D}/paper_sign.toml --out ${RD} --force
  STDOUT "FAILS +every Monte Carlo case converges" HAS_FILES out_review_diverged/report.html)
set_tests_properties(cli.review_refuses_nonempty cli.review_verify_fresh PROPERTIES DEPENDS cli.review_quick_out)
# Stages skipped on request say so, and --verify reruns the review with the same stages skipped.
set(RS ${O}/out_review_skipped)
sjacert_cli_test(review_skip CODE 1 ARGS review --quick --skip envelope,design,monte_carlo,region,optimization,robustness
  --out ${RS} --force STDOUT "not covered +certified attraction region" HAS_FILES out_review_skipped/report.html)
sjacert_cli_test(review_verify_skipped CODE 0 ARGS review --verify ${RS}/certificate.json STDOUT "reproduced")
set_tests_properties(cli.review_verify_skipped PROPERTIES DEPENDS cli.review_skip)
# A certificate does not depend on the machine: written with 3 threads, verified with 1.
set(RT ${O}/out_review_threads)
sjacert_cli_test(review_threads_out CODE 1 ARGS review --quick --threads 3 --out ${RT} --force
  HAS_FILES out_review_threads/certificate.json)
sjacert_cli_test(review_verify_other_threads CODE 0 ARGS review --verify ${RT}/certificate.json --threads 1
  STDOUT "reproduced")
set_tests_properties(cli.review_verify_other_threads PROPERTIES DEPENDS cli.review_threads_out)
sjacert_cli_test(review_skip_unknown CODE 2 ARGS review --quick --skip regoin STDERR "--skip regoin: not a stage")
sjacert_cli_test(review_verify_with_skip CODE 2 ARGS review --verify ${R}/certificate.json --skip region
  STDERR "excludes")

find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  set(CHECK ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/review_check.py)
  set(EXE $<TARGET_FILE:sjacert>)
  add_test(NAME cli.review_certificate_keys COMMAND ${CHECK} keys ${R}/certificate.json)
  add_test(NAME cli.review_agrees_with_certify_analyze COMMAND ${CHECK} agree ${R}/certificate.json ${EXE})
  add_test(NAME cli.review_html_self_contained COMMAND ${CHECK} html ${R}/report.html ${R}/certificate.json)
  # Deterministic numbers (epsilon; the region's (46) margin), bit for bit, and a sampled one (a
  # validation cost of the optimization), within the tolerance: all changed in one copy, each named.
  add_test(NAME cli.review_verify_changed_number
    COMMAND ${CHECK} tamper ${R}/certificate.json ${EXE} /results/point/dominance/epsilon
            /results/region/points/0/certified/paper/test_margin /results/optimization/validation/best/cost)
  add_test(NAME cli.review_verify_changed_p_star COMMAND ${CHECK} tamper ${R}/certificate.json ${EXE} /results/box/p_star)
  # The robustness blocks: the worst case found (within the tolerance) and an eigenvalue abscissa
  # of the margins (bit for bit).
  add_test(NAME cli.review_verify_changed_robustness
    COMMAND ${CHECK} tamper ${R}/certificate.json ${EXE} /results/robustness/falsification/worst/value
            /results/robustness/margins/points/0/spectral_abscissa)
  add_test(NAME cli.review_stages_agree_with_region_optimize COMMAND ${CHECK} stages ${R}/certificate.json ${EXE})
  add_test(NAME cli.review_html_skipped COMMAND ${CHECK} html ${RS}/report.html ${RS}/certificate.json)
  set_tests_properties(cli.review_html_skipped PROPERTIES DEPENDS cli.review_skip LABELS cli TIMEOUT 300)
  add_test(NAME cli.review_verify_edited_scenario COMMAND ${CHECK} edit-scenario ${R}/certificate.json ${EXE} text)
  add_test(NAME cli.review_verify_edited_scenario_rehashed
    COMMAND ${CHECK} edit-scenario ${R}/certificate.json ${EXE} rehash)
  add_test(NAME cli.review_html_diverged COMMAND ${CHECK} html ${RD}/report.html ${RD}/certificate.json)
  # Injected fields, a forged seed and a forged commit are differences; another machine's
  # environment block is not.
  add_test(NAME cli.review_verify_forged COMMAND ${CHECK} forge ${R}/certificate.json ${EXE})
  add_test(NAME cli.review_verify_other_environment COMMAND ${CHECK} environment ${R}/certificate.json ${EXE})
  set_tests_properties(cli.review_verify_forged cli.review_verify_other_environment PROPERTIES
                       DEPENDS cli.review_quick_out LABELS cli TIMEOUT 300)
  # SIGINT/SIGTERM at random moments, in the write phase too: complete output with the review's
  # own exit code, or 130/143 and nothing left.
  add_test(NAME cli.review_interrupted COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/interrupt_check.py
           ${EXE} ${O}/review_interrupted 12)
  set_tests_properties(cli.review_interrupted PROPERTIES LABELS "cli;slow" TIMEOUT 300)
  # A certificate written by 2 MPI ranks verifies in one process.
  if(SJACERT_WITH_MPI AND MPIEXEC_EXECUTABLE AND NOT SJACERT_SANITIZE)
    set(RM ${O}/out_review_mpi)
    add_test(NAME cli.review_mpi_out COMMAND ${CMAKE_COMMAND} -E env OMPI_ALLOW_RUN_AS_ROOT=1
             OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
             ${CMAKE_COMMAND} "-DEXE=${MPIEXEC_EXECUTABLE}" "-DCMD=-np;2;$<TARGET_FILE:sjacert>;review;--quick;--out;${RM};--force"
             "-DCODE=1" "-DWORKDIR=${CMAKE_CURRENT_BINARY_DIR}" "-DHAS_FILES=out_review_mpi/certificate.json"
             -P ${SJACERT_EXPECT})
    sjacert_cli_test(review_verify_mpi CODE 0 ARGS review --verify ${RM}/certificate.json STDOUT "reproduced")
    set_tests_properties(cli.review_mpi_out PROPERTIES LABELS cli TIMEOUT 300)
    set_tests_properties(cli.review_verify_mpi PROPERTIES DEPENDS cli.review_mpi_out)
  endif()
  set(review_checks cli.review_certificate_keys cli.review_agrees_with_certify_analyze cli.review_html_self_contained
      cli.review_verify_changed_number cli.review_verify_changed_p_star cli.review_verify_changed_robustness
      cli.review_verify_edited_scenario
      cli.review_verify_edited_scenario_rehashed
      cli.review_stages_agree_with_region_optimize)
  set_tests_properties(${review_checks} PROPERTIES DEPENDS cli.review_quick_out LABELS cli TIMEOUT 300)
  set_tests_properties(cli.review_html_diverged PROPERTIES DEPENDS cli.review_diverged LABELS cli TIMEOUT 300)
  # The report in a real headless browser (Debian's chromium, which .ci/install-deps installs):
  # reported as skipped, not failed, where chromium is not installed.
  find_program(SJACERT_CHROMIUM NAMES chromium chromium-browser)
  set(chromium ${SJACERT_CHROMIUM})
  if(NOT SJACERT_CHROMIUM)
    set(chromium none)
  endif()
  add_test(NAME cli.review_headless_browser COMMAND ${CHECK} dom ${R}/report.html ${R}/certificate.json ${chromium})
  set_tests_properties(cli.review_headless_browser PROPERTIES DEPENDS cli.review_quick_out LABELS "cli;browser"
                       TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
