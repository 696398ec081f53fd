# Command-line behaviour of the real binary: exit codes, one-line errors naming the key,
# no partial output files.
set(SJACERT_EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/expect.cmake)
set(SJACERT_CLI_DATA ${CMAKE_CURRENT_BINARY_DIR}/data)

# Bad-input files are the bantam preset with one line edited, generated at configure time so
# that no copy of the paper's numbers lives in the tests.
file(READ ${PROJECT_SOURCE_DIR}/model/presets/bantam.toml SJACERT_BANTAM)
function(sjacert_edited_preset file regex replacement)
  string(REGEX REPLACE "${regex}" "${replacement}" text "${SJACERT_BANTAM}")
  if(text STREQUAL SJACERT_BANTAM)
    message(FATAL_ERROR "edit '${regex}' for ${file} matched nothing")
  endif()
  file(WRITE ${SJACERT_CLI_DATA}/${file} "${text}")
endfunction()
sjacert_edited_preset(malformed.toml "\ngamma = [^\n]*" "\ngamma = = 0.3")
sjacert_edited_preset(missing_gamma.toml "\ngamma = [^\n]*" "\n")
sjacert_edited_preset(wrong_size.toml "\nk_s = [^\n]*" "\nk_s = [0.1, 0.2]")
sjacert_edited_preset(nan.toml "\ngamma = [^\n]*" "\ngamma = nan")
sjacert_edited_preset(negative_theta.toml "\ntheta1_hat = \\[([^,]*), ([^,]*), [^,]*," "\ntheta1_hat = [\\1, \\2, 0.0,")
sjacert_edited_preset(theta2_guard.toml "\nepsilon_sat = [^\n]*" "\nepsilon_sat = 100.0")
sjacert_edited_preset(negative_gain.toml "\nbeta = \\[([^,]*), [^,]*," "\nbeta = [\\1, -0.3,")
sjacert_edited_preset(sampled_slow.toml "\n(epsilon_sat = [^\n]*)" "\n\\1\nsample_period = 0.05")
sjacert_edited_preset(sampled_negative.toml "\n(epsilon_sat = [^\n]*)" "\n\\1\ndelay = -0.01")
sjacert_edited_preset(singular_B.toml "\nB = \\[\\[[^]]*\\]" "\nB = [[0.0, 0.0, 0.0, 0.0, 0.0, 0.0]")

# sjacert_cli_test(NAME CODE <code> ARGS <args...> [STDERR regex] [STDOUT regex] [NO_DIR dir] [HAS_FILES f...]
#                  [KILL_AFTER seconds])
function(sjacert_cli_test name)
  cmake_parse_arguments(ARG "" "CODE;STDERR;STDOUT;NO_DIR;KILL_AFTER" "ARGS;HAS_FILES;LACKS_FILES" ${ARGN})
  add_test(NAME cli.${name}
    COMMAND ${CMAKE_COMMAND} "-DEXE=$<TARGET_FILE:sjacert>" "-DCMD=${ARG_ARGS}" "-DCODE=${ARG_CODE}"
            "-DSTDERR=${ARG_STDERR}" "-DSTDOUT=${ARG_STDOUT}" "-DNO_DIR=${ARG_NO_DIR}" "-DKILL_AFTER=${ARG_KILL_AFTER}"
            "-DHAS_FILES=${ARG_HAS_FILES}" "-DLACKS_FILES=${ARG_LACKS_FILES}" "-DWORKDIR=${CMAKE_CURRENT_BINARY_DIR}" -P ${SJACERT_EXPECT})
  set_tests_properties(cli.${name} PROPERTIES LABELS cli TIMEOUT 300)
endfunction()

set(D ${SJACERT_CLI_DATA})
set(O ${CMAKE_CURRENT_BINARY_DIR})

sjacert_cli_test(presets CODE 0 ARGS presets STDOUT "bantam-b33")
sjacert_cli_test(help CODE 0 ARGS montecarlo --help STDOUT "--seed")
sjacert_cli_test(no_command CODE 2 ARGS "" STDERR "a command is required; the commands are presets, show-config, .*review")
sjacert_cli_test(unknown_option CODE 2 ARGS simulate --frobnicate STDERR "frobnicate")
sjacert_cli_test(unknown_preset CODE 2 ARGS simulate --preset nope STDERR "unknown preset 'nope'")
sjacert_cli_test(unreadable_file CODE 2 ARGS simulate --config ${D}/does-not-exist.toml
  STDERR "does-not-exist.toml: cannot open")
sjacert_cli_test(malformed_toml CODE 2 ARGS simulate --config ${D}/malformed.toml --out ${O}/out_malformed
  STDERR "malformed.toml:[0-9]+:[0-9]+: malformed TOML" NO_DIR ${O}/out_malformed)
sjacert_cli_test(missing_key CODE 2 ARGS montecarlo --config ${D}/missing_gamma.toml --out ${O}/out_missing
  STDERR "missing_gamma.toml: gains.gamma: missing key" NO_DIR ${O}/out_missing)
sjacert_cli_test(wrong_size CODE 2 ARGS simulate --config ${D}/wrong_size.toml
  STDERR "wrong_size.toml:[0-9]+: gains.k_s: expected 3 entries")
sjacert_cli_test(nan_value CODE 2 ARGS simulate --config ${D}/nan.toml STDERR "nan.toml:[0-9]+: gains.gamma: value is not finite")
sjacert_cli_test(nonpositive_theta CODE 2 ARGS simulate --config ${D}/negative_theta.toml
  STDERR "negative_theta.toml:[0-9]+: sja.theta1_hat\\[2\\] = 0: must be positive")
sjacert_cli_test(theta2_below_guard CODE 2 ARGS simulate --config ${D}/theta2_guard.toml
  STDERR "theta2_guard.toml:[0-9]+: sja.theta2_hat\\[0\\] = .*: must exceed controller.epsilon_sat")
sjacert_cli_test(negative_gain CODE 2 ARGS simulate --config ${D}/negative_gain.toml
  STDERR "negative_gain.toml:[0-9]+: gains.beta\\[1\\] = -0.3: must be >= 0")
sjacert_cli_test(singular_B CODE 2 ARGS simulate --config ${D}/singular_B.toml
  STDERR "singular_B.toml: plant.B_hat: rank-deficient")
sjacert_cli_test(bad_deviation CODE 2 ARGS montecarlo --deviation 1.5 STDERR "--deviation")
sjacert_cli_test(bad_cases CODE 2 ARGS montecarlo --cases 0 --out ${O}/out_cases STDERR "--cases" NO_DIR ${O}/out_cases)
sjacert_cli_test(simulate_outputs CODE 0 ARGS simulate --out out_sim --force
  HAS_FILES out_sim/simulation.csv out_sim/fig4_error_norm.svg out_sim/fig9_state_x1.svg)
sjacert_cli_test(montecarlo_json CODE 0 ARGS montecarlo --cases 4 --json
  STDOUT "\"converged\": 4,.*\"total\": 4")
sjacert_cli_test(replay_case CODE 0 ARGS simulate --case 3 --seed 5 --json STDOUT "\"status\": \"completed\"")
sjacert_cli_test(seed_without_case CODE 2 ARGS simulate --seed 5 STDERR "--seed requires --case")
include(${CMAKE_CURRENT_SOURCE_DIR}/analyze_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/verdict_tests.cmake)

add_test(NAME cli.readme_examples
  COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md "-DEXE=$<TARGET_FILE:sjacert>"
          -DWORKDIR=${CMAKE_CURRENT_BINARY_DIR}/readme_examples -DSOURCE=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/readme_examples.cmake)
set_tests_properties(cli.readme_examples PROPERTIES LABELS "cli;slow" TIMEOUT 900)
# --- certify / envelope / design (issue 4): exit 0 certified, 1 not certified, 2 bad input
sjacert_edited_preset(large_beta.toml "\nbeta = [^\n]*" "\nbeta = [1.0e5, 1.0e5, 1.0e5]")
# A large beta proves (33) over the box, but the paper's k_s fails (46): not certified (the box
# verdict once left (46) out and said "CERTIFIED over the whole box" here).
sjacert_cli_test(certify_large_beta_ks_refuted CODE 1 ARGS certify --config ${D}/large_beta.toml --deviation 0.1
  STDOUT "verdict: NOT CERTIFIED over the box \\(proven: minors \\(20\\), dominance \\(21\\), beta \\(33\\); refuted: \\(46\\)\\)")
sjacert_cli_test(certify_not_certified CODE 1 ARGS certify STDOUT "counterexample \\(dominance\\)")
sjacert_cli_test(certify_bad_deviation CODE 2 ARGS certify --deviation 1.5 STDERR "--deviation")
sjacert_cli_test(envelope_bad_steps CODE 2 ARGS envelope --steps 0 --out ${O}/out_env_bad STDERR "--steps"
  NO_DIR ${O}/out_env_bad)
sjacert_cli_test(envelope_out CODE 0 ARGS envelope --steps 2 --samples 200 --out ${O}/out_env --force
  HAS_FILES out_env/envelope.json out_env/envelope.csv out_env/envelope_epsilon.svg out_env/envelope_fractions.svg)
sjacert_cli_test(design_orderings CODE 0 ARGS design --orderings --no-validate --json STDOUT "best_p_star")
sjacert_cli_test(config_is_directory CODE 2 ARGS simulate --config ${D} STDERR "is a directory")

# --- exit codes that mean one thing (0 success, 1 negative verdict, 2 bad input, 3 cannot write)
sjacert_cli_test(version CODE 0 ARGS --version STDOUT "^sjacert [0-9]+\\.[0-9]+\\.[0-9]+ \\(commit ")
sjacert_edited_preset(mistyped_key.toml "\nhorizon = " "\nhorizn = ")
sjacert_cli_test(unknown_key CODE 2 ARGS montecarlo --config ${D}/mistyped_key.toml
  STDERR "mistyped_key.toml:[0-9]+: simulation.horizn: unknown key \\(did you mean 'simulation.horizon'\\?\\)")
sjacert_edited_preset(tiny_step.toml "\nstep = [^\n]*" "\nstep = 1e-300")
sjacert_cli_test(zero_step_count CODE 2 ARGS montecarlo --config ${D}/tiny_step.toml STDERR "simulation.step = 1e-300: needs")
sjacert_cli_test(negative_case CODE 2 ARGS simulate --case -1 STDERR "--case")
sjacert_cli_test(negative_cases CODE 2 ARGS montecarlo --cases -1 STDERR "--cases")
sjacert_cli_test(negative_deviation CODE 2 ARGS certify --deviation -1 STDERR "--deviation")
sjacert_cli_test(empty_out CODE 2 ARGS simulate --out "" STDERR "--out")
sjacert_cli_test(cases_without_simulate CODE 2 ARGS envelope --cases 5 STDERR "--cases requires --simulate")
sjacert_cli_test(cases_without_validation CODE 2 ARGS design --no-validate --cases 50 STDERR "--no-validate excludes --cases")
file(WRITE ${SJACERT_CLI_DATA}/a_file "not a directory\n")
sjacert_cli_test(cannot_write CODE 3 ARGS simulate --out ${D}/a_file/out STDERR "cannot write output: .*a_file/out")
sjacert_edited_preset(paper_sign.toml "\nmu1_sign = [^\n]*" "\nmu1_sign = \"paper\"")
sjacert_cli_test(fail_on_diverge CODE 1 ARGS montecarlo --config ${D}/paper_sign.toml --cases 2 --fail-on-diverge
  STDOUT "converged 0/2")
sjacert_edited_preset(high_gains.toml "\nk_s = [^\n]*" "\nk_s = [20000.0, 20000.0, 20000.0]")
sjacert_cli_test(unstable_step CODE 2 ARGS simulate --config ${D}/high_gains.toml
  STDERR "simulation.step: RK4 step 0.001 s is outside the stability region.*--allow-unstable-step")
# --force replaces an --out directory and does nothing else (issue 19).
sjacert_cli_test(unstable_step_force_is_not_enough CODE 2 ARGS simulate --config ${D}/high_gains.toml --force
  STDERR "simulation.step: RK4 step 0.001 s is outside the stability region")
sjacert_cli_test(unstable_step_allowed CODE 0 ARGS simulate --config ${D}/high_gains.toml --allow-unstable-step --json
  STDOUT "\"status\": \"diverged\".*\"step_stability\": \"unstable\"")
sjacert_cli_test(unstable_step_optimize CODE 2 ARGS optimize --config ${D}/high_gains.toml --budget 3
  STDERR "simulation.step: RK4 step 0.001 s is outside the stability region")
# k_s = 5000 at the 1 ms step: the guard clips for the whole horizon and the tail error looks
# converged, but no case at a step outside the stability region counts as converged.
sjacert_edited_preset(clipping_gains.toml "\nk_s = [^\n]*" "\nk_s = [5000.0, 5000.0, 5000.0]")
sjacert_cli_test(unstable_step_montecarlo CODE 0 ARGS montecarlo --config ${D}/clipping_gains.toml --cases 5
  --allow-unstable-step STDOUT "UNSTABLE.*converged 0/5, diverged 0, UNSTABLE STEP 5"
  STDERR "warning: RK4 step 0.001 s is outside the stability region.*never counts as converged")
sjacert_cli_test(unstable_step_envelope CODE 0 ARGS envelope --config ${D}/clipping_gains.toml --steps 1 --samples 10
  --simulate --cases 3 --allow-unstable-step --json STDOUT "\"cases\": 3,[^}]*\"converged\": 0,.*\"cases\": 3,[^}]*\"converged\": 0,")
# --out replaces a non-empty directory only with --force, and then whole: no old file stays.
sjacert_cli_test(out_first CODE 0 ARGS montecarlo --cases 3 --per-case-csv --out ${O}/out_replace --force
  HAS_FILES out_replace/case_002.csv)
sjacert_cli_test(out_refuses CODE 2 ARGS montecarlo --cases 2 --out ${O}/out_replace STDERR "non-empty directory")
sjacert_cli_test(out_replaced CODE 0 ARGS montecarlo --cases 2 --per-case-csv --out ${O}/out_replace --force
  HAS_FILES out_replace/case_001.csv LACKS_FILES out_replace/case_002.csv)
set_tests_properties(cli.out_refuses PROPERTIES DEPENDS cli.out_first)
set_tests_properties(cli.out_replaced PROPERTIES DEPENDS cli.out_refuses)

include(${CMAKE_CURRENT_SOURCE_DIR}/identify_tests.cmake)

# --- region (issue 8): exit 0 a certified set at some scale, 1 none at any scale, 2 bad input
sjacert_edited_preset(no_gust.toml "\nenabled = true" "\nenabled = false")
sjacert_edited_preset(negative_rho_f.toml "\n\\[montecarlo\\]" "\n[region]\nrho_f = [0.0, -1.0]\n\n[montecarlo]")
sjacert_cli_test(region_bad_scale CODE 2 ARGS region --ks-scale 1:0.5:3 STDERR "--ks-scale 1:0.5:3: the last scale")
sjacert_cli_test(region_bad_axis CODE 2 ARGS region --axis 4 --out ${O}/out_region_bad STDERR "--axis: 4 is not a state"
  NO_DIR ${O}/out_region_bad)
sjacert_cli_test(region_bad_margin CODE 2 ARGS region --beta-margin 0.5 STDERR "--beta-margin")
sjacert_cli_test(region_bad_rho_f CODE 2 ARGS region --config ${D}/negative_rho_f.toml
  STDERR "negative_rho_f.toml:[0-9]+: region.rho_f\\[1\\] = -1")
sjacert_cli_test(region_not_certified CODE 1 ARGS region --ks-scale 1e5:1e5:1 --beta-margin 1.1 --no-basin
  STDOUT "guard_exceeded.*no certified set at any scale")
sjacert_cli_test(region_certified CODE 0 ARGS region --config ${D}/no_gust.toml --ks-scale 1e5:1e5:1 --beta-margin 1.1
  --no-basin --json STDOUT "\"certified_radius_W\": [0-9]")
# The same scenario with the mu1 sign printed in (16): nothing is certified (the proof's premise).
file(WRITE ${SJACERT_CLI_DATA}/paper_sign_layer.toml "[controller]\nmu1_sign = \"paper\"\n")
sjacert_cli_test(region_paper_sign CODE 1 ARGS region --config ${D}/no_gust.toml --config ${D}/paper_sign_layer.toml
  --ks-scale 1e5:1e5:1 --beta-margin 1.1 --no-basin STDOUT "controller_sign.*no certified set at any scale")
sjacert_cli_test(region_out CODE 0 ARGS region --config ${D}/no_gust.toml --ks-scale 1:1e5:2 --beta-margin 1.1
  --directions 2 --out ${O}/out_region --force
  HAS_FILES out_region/region.json out_region/region.csv out_region/region_radius.svg out_region/region_basin.svg)

# --- never a silent wrong answer (issue 13)
# The sign printed in (16): the conditions hold, the proof does not apply; certify and analyze say so.
sjacert_edited_preset(paper_sign.toml "\nmu1_sign = \"convergent\"" "\nmu1_sign = \"paper\"")
sjacert_cli_test(certify_paper_sign CODE 1 ARGS certify --config ${D}/paper_sign.toml
  STDOUT "NOT CERTIFIED.*mu1_sign = \"paper\"")
sjacert_cli_test(analyze_paper_sign CODE 1 ARGS analyze --config ${D}/paper_sign.toml STDOUT "controller_sign")
# A gust far in the future would need billions of disturbance samples: rejected, the key named.
sjacert_edited_preset(far_onset.toml "\nonset = [^\n]*" "\nonset = 1e7")
sjacert_cli_test(analyze_far_onset CODE 2 ARGS analyze --config ${D}/far_onset.toml STDERR "gust.onset = 1e\\+07")
# Zero envelope samples: fractions are not numbers.
sjacert_cli_test(envelope_no_samples CODE 0 ARGS envelope --samples 0 --steps 2 STDOUT " n/a ")
# --- optimize (issue 9): exit 0 success, 1 infeasible or worse than the start on validation, 2 bad input
sjacert_cli_test(optimize_out CODE 0 ARGS optimize --budget 8 --train-cases 3 --validate-cases 4 --threads 2
  --out ${O}/out_opt --force STDERR "one evaluation \\(3 training cases\\) took"
  HAS_FILES out_opt/gains.toml out_opt/optimize.json out_opt/optimize.txt out_opt/validation_error.svg
            out_opt/validation_cases.svg out_opt/convergence.svg)
set_tests_properties(cli.optimize_out PROPERTIES FIXTURES_SETUP optimized_gains)
# The gains fragment layers on top of the scenario (later files override keys).
sjacert_cli_test(optimize_gains_layer CODE 0 ARGS simulate --preset bantam --config ${O}/out_opt/gains.toml --json
  STDOUT "\"status\": \"completed\"")
set_tests_properties(cli.optimize_gains_layer PROPERTIES FIXTURES_REQUIRED optimized_gains)
sjacert_cli_test(optimize_json CODE 0 ARGS optimize --budget 4 --train-cases 2 --validate-cases 3 --validate-seed 5
  --algorithm none+cobyla --json
  STDOUT "\"algorithm\": \"none\\+cobyla\".*\"best\": {.*\"ks\".*\"validation\": {.*\"best\": {.*\"converged\".*\"seed\": 5")
file(WRITE ${SJACERT_CLI_DATA}/min_p_star.toml "[optimize]\nmin_p_star = 0.9\ntrain_cases = 2\nvalidate_cases = 2\n")
sjacert_cli_test(optimize_infeasible CODE 1 ARGS optimize --preset bantam --config ${D}/min_p_star.toml --budget 4
  STDOUT "verdict: infeasible")
# Issue 19: the certificate conditions of the start are kept (bantam with large gains satisfies
# (33) and W > 0); turned off, a lost condition is the first line and exit 1; show-config
# writes the keys.
file(WRITE ${SJACERT_CLI_DATA}/large_gains.toml "[gains]\nk_s = [2000.0, 3000.0, 46000.0]\nbeta = [2000.0, 2000.0, 2000.0]\n"
  "[simulation]\nstep = 2e-5\nhorizon = 1.0\n[optimize]\ntrain_cases = 2\nvalidate_cases = 2\n")
file(WRITE ${SJACERT_CLI_DATA}/no_keep.toml "[optimize]\nkeep_certificate = false\n")
sjacert_cli_test(optimize_keeps_certificate CODE 0 ARGS optimize --preset bantam --config ${D}/large_gains.toml --budget 8 --json
  STDOUT "\"certificate_lost\": \\[\\]")
sjacert_cli_test(optimize_certificate_lost CODE 1 ARGS optimize --preset bantam --config ${D}/large_gains.toml --config ${D}/no_keep.toml
  --budget 6 STDOUT "^CERTIFICATE LOST: the best gains fail the k_s condition W > 0.*verdict: certificate lost")
sjacert_cli_test(optimize_settings_written CODE 0 ARGS show-config STDOUT "bound_factor = 100.*keep_certificate = true")
sjacert_cli_test(optimize_bad_budget CODE 2 ARGS optimize --budget 1 STDERR "--budget")
sjacert_cli_test(optimize_bad_algorithm CODE 2 ARGS optimize --algorithm crs2+frobnicate STDERR "--algorithm")
sjacert_cli_test(optimize_same_seeds CODE 2 ARGS optimize --validate-seed 1 --out ${O}/out_opt_seed
  STDERR "optimize.validate_seed = 1: must differ from optimize.train_seed" NO_DIR ${O}/out_opt_seed)

# A study larger than one run may hold in memory is refused before it starts.
sjacert_edited_preset(huge_study.toml "\ncases = [^\n]*" "\ncases = 4294967297")
sjacert_cli_test(montecarlo_too_many_cases CODE 2 ARGS montecarlo --config ${D}/huge_study.toml
  STDERR "montecarlo.cases: 4294967297 must lie in \\[1, 10000000\\]")
sjacert_cli_test(montecarlo_too_many_cases_option CODE 2 ARGS montecarlo --cases 4294967297 STDERR "--cases")

# --- golden files of the reports (tests/golden/; SJACERT_UPDATE_GOLDEN=1 rewrites them) and the
# documented JSON keys of analyze (README, "JSON fields").
set(G ${PROJECT_SOURCE_DIR}/tests/golden)
function(sjacert_golden name)
  cmake_parse_arguments(ARG "" "" "ARGS;JSON_NULL" ${ARGN})
  add_test(NAME cli.golden_${name}
           COMMAND ${CMAKE_COMMAND} "-DEXE=$<TARGET_FILE:sjacert>" "-DCMD=${ARG_ARGS}" -DGOLDEN=${G}/${name}.txt
                   "-DJSON_NULL=${ARG_JSON_NULL}" -DACTUAL=${CMAKE_CURRENT_BINARY_DIR}/${name}.actual
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/golden.cmake)
  set_tests_properties(cli.golden_${name} PROPERTIES LABELS cli TIMEOUT 300)
endfunction()
sjacert_golden(analyze_small ARGS analyze --config ${G}/small_2x4.toml)
sjacert_golden(analyze_small_json ARGS analyze --config ${G}/small_2x4.toml --json)
sjacert_golden(certify_small ARGS certify --config ${G}/small_2x4.toml)
sjacert_golden(certify_small_json ARGS certify --config ${G}/small_2x4.toml --json)
sjacert_golden(envelope_small ARGS envelope --config ${G}/small_2x4.toml --steps 3 --samples 2000)
# Every other renderer, text and JSON, on the same small scenario with small budgets.
sjacert_golden(envelope_small_json ARGS envelope --config ${G}/small_2x4.toml --steps 3 --samples 2000 --json)
sjacert_golden(design_small ARGS design --config ${G}/small_2x4.toml --orderings --cases 4)
sjacert_golden(design_small_json ARGS design --config ${G}/small_2x4.toml --orderings --cases 4 --json)
sjacert_golden(simulate_small ARGS simulate --config ${G}/small_2x4.toml)
sjacert_golden(simulate_small_json ARGS simulate --config ${G}/small_2x4.toml --json)
sjacert_golden(montecarlo_small ARGS montecarlo --config ${G}/small_2x4.toml --cases 6 --seed 3)
sjacert_golden(montecarlo_small_json ARGS montecarlo --config ${G}/small_2x4.toml --cases 6 --seed 3 --json)
sjacert_golden(region_small ARGS region --config ${G}/small_2x4.toml --ks-scale 0.5:2:3 --directions 2)
sjacert_golden(region_small_json ARGS region --config ${G}/small_2x4.toml --ks-scale 0.5:2:3 --directions 2 --json)
sjacert_golden(optimize_small ARGS optimize --config ${G}/small_2x4.toml --budget 8 --train-cases 3 --validate-cases 3)
sjacert_golden(optimize_small_json ARGS optimize --config ${G}/small_2x4.toml --budget 8 --train-cases 3 --validate-cases 3 --json)
sjacert_golden(falsify_small ARGS falsify --config ${G}/small_2x4.toml --budget 12)
sjacert_golden(falsify_small_json ARGS falsify --config ${G}/small_2x4.toml --measure peak_u --budget 12 --json)
sjacert_golden(margins_small ARGS margins --config ${G}/small_2x4.toml --frequencies 400)
sjacert_golden(margins_small_json ARGS margins --config ${G}/small_2x4.toml --frequencies 400 --json)
sjacert_golden(robustness_small ARGS robustness --config ${G}/small_2x4.toml --cases 3 --bisections 3)
sjacert_golden(robustness_small_json ARGS robustness --config ${G}/small_2x4.toml --cases 3 --bisections 3 --json)
sjacert_golden(identify_small ARGS identify --bench ${G}/bench_small.csv)
sjacert_golden(identify_small_json ARGS identify --bench ${G}/bench_small.csv --json)
sjacert_golden(review_small ARGS review --config ${G}/small_2x4.toml --quick --skip identification)
# The certificate, without what names the machine, the moment, the build and the checkout's path
# (the embedded scenario names it, so its SHA-256 does).
sjacert_golden(review_small_json ARGS review --config ${G}/small_2x4.toml --quick --skip identification --json
  JSON_NULL environment sjacert reproduction.git_commit reproduction.sjacert_version reproduction.scenario_sha256
  scenario.sha256)
# The HTML report, its figures reduced to <svg/>.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME cli.golden_review_html
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/html_golden.py $<TARGET_FILE:sjacert>
                   ${G}/small_2x4.toml ${G}/review_small_html.txt ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(cli.golden_review_html PROPERTIES LABELS cli TIMEOUT 300)
endif()
set(_analyze_keys
  decomposition.exists decomposition.minors decomposition.pivots decomposition.pivot_threshold
  decomposition.failed_minor decomposition.S decomposition.T decomposition.S_eigenvalues decomposition.residual
  decomposition.relative_residual decomposition.message
  assumption3.minors_positive assumption3.symmetric_part_min_eig assumption3.symmetric_part_positive_definite
  assumption3.used
  dominance.margins dominance.epsilon dominance.Q dominance.passed
  beta.zeta_Nd1 beta.zeta_dNd1 beta.required beta.given beta.margins beta.passed beta.horizon beta.samples
  beta.details
  ks.rho2 ks.lambda0 ks.lambda_min_ks ks.required ks.margin ks.passed ks.W_min_eig ks.W_passed ks.M ks.W
  ks.scaling.status ks.scaling.c_lower ks.scaling.c_upper ks.scaling.best_c ks.scaling.best_margin
  ks.scaling.message ks.W_scaling.status
  certified certified_with_W failing message warnings theta_star.theta1 theta_star.theta2 theta_star.lambda
  Omega K X)
add_test(NAME cli.analyze_documented_keys
         COMMAND ${CMAKE_COMMAND} "-DEXE=$<TARGET_FILE:sjacert>" "-DCMD=analyze;--json" "-DKEYS=${_analyze_keys}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/json_keys.cmake)
set_tests_properties(cli.analyze_documented_keys PROPERTIES LABELS cli TIMEOUT 120)
# Every JSON document names the program that produced it.
sjacert_cli_test(json_names_version CODE 0 ARGS montecarlo --cases 1 --json
  STDOUT "\"sjacert\": {[^}]*\"commit\": \"[^\"]+\",[^}]*\"version\": \"[0-9]+\\.[0-9]+\\.[0-9]+\"")
include(${CMAKE_CURRENT_SOURCE_DIR}/review_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/figure_tests.cmake)
# design on a square B: no null-space freedom, said so (not "NLopt, 0 evaluations, failed").
file(WRITE ${SJACERT_CLI_DATA}/square_B.toml "[scenario]\nname = \"square\"\n[plant]\nA = [[-1.0, 0.5], [0.0, -2.0]]\n\
B = [[1.0, 0.2], [0.1, 1.0]]\n[sja]\ntheta1_hat = [10, 11]\ntheta2_hat = [5, 5]\n[reference]\nA_m = [[-2.0, 0.0], [0.0, -3.0]]\n\
B_m = [1.0, 1.0]\n[gains]\nk_s = 1.5\nbeta = [0.5, 0.5]\ngamma = 1.0\n[uncertainty]\ntheta1_deviation = 0.3\n\
theta2_deviation = 0.3\n[initial]\nx0 = [0.5, -0.5]\n")
sjacert_cli_test(design_square_B CODE 0 ARGS design --config ${D}/square_B.toml --no-validate
  STDOUT "no null-space freedom")
# The state order is a configuration key; design --out writes the best design (its order and K
# at full precision) as a complete scenario, and certify of that file gives design's p*.
add_test(NAME cli.design_out_certify
         COMMAND ${CMAKE_COMMAND} "-DEXE=$<TARGET_FILE:sjacert>" -DWORKDIR=${CMAKE_CURRENT_BINARY_DIR}/design_roundtrip
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/design_roundtrip.cmake)
set_tests_properties(cli.design_out_certify PROPERTIES LABELS cli TIMEOUT 300)
sjacert_cli_test(design_out_refuses CODE 2 ARGS design --no-validate --out ${D} STDERR "non-empty directory")
sjacert_edited_preset(state_order.toml "\nmu1_sign = [^\n]*" "\\0\nstate_order = [2, 0, 1]")
sjacert_cli_test(certify_state_order CODE 1 ARGS certify --config ${D}/state_order.toml --json
  STDOUT "\"state_order\": \\[[ \n]*2,[ \n]*0,[ \n]*1[ \n]*\\]")
sjacert_cli_test(analyze_state_order CODE 1 ARGS analyze --config ${D}/state_order.toml
  STDOUT "state order: 2, 0, 1")
sjacert_edited_preset(state_order_repeated.toml "\nmu1_sign = [^\n]*" "\\0\nstate_order = [2, 0, 2]")
sjacert_cli_test(state_order_repeated CODE 2 ARGS certify --config ${D}/state_order_repeated.toml
  STDERR "state_order_repeated.toml:[0-9]+: controller.state_order\\[2\\] = 2: state 2 is already at controller.state_order\\[0\\]")
sjacert_edited_preset(state_order_short.toml "\nmu1_sign = [^\n]*" "\\0\nstate_order = [1, 0]")
sjacert_cli_test(state_order_short CODE 2 ARGS analyze --config ${D}/state_order_short.toml
  STDERR "state_order_short.toml:[0-9]+: controller.state_order: expected 3 entries, got 2")
sjacert_edited_preset(state_order_range.toml "\nmu1_sign = [^\n]*" "\\0\nstate_order = [0, 1, 3]")
sjacert_cli_test(state_order_range CODE 2 ARGS envelope --config ${D}/state_order_range.toml
  STDERR "state_order_range.toml:[0-9]+: controller.state_order\\[2\\]: 3 must lie in \\[0, 2\\]")
# Memory does not grow with the figures: --out streams the series through them, so the series of
# one slice (tens of MB) are all a million-case study holds beside its summaries, which the budget
# still bounds (here refused under a budget of 500 MB, naming --cases, before any output).
sjacert_cli_test(montecarlo_series_memory CODE 2 ARGS montecarlo --cases 1000000 --out ${O}/out_huge
  STDERR "--cases: 1000000 cases .*, 0\\.0[0-9]+ GB of time series for the figures would need about [0-9]+ MB of memory, above the memory budget of 500 MB"
  NO_DIR ${O}/out_huge)
set_tests_properties(cli.montecarlo_series_memory PROPERTIES ENVIRONMENT SJACERT_MEMORY_BUDGET=500M)
include(${CMAKE_CURRENT_SOURCE_DIR}/scale_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/command_line_tests.cmake)
