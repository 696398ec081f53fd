# Command-line integrity (issue 20): numbers read exactly at their type, work announced and
# bounded, and the conventions of usage.  Included by tests/cli/CMakeLists.txt.

# --- numbers are never silently changed: an integer option takes a decimal integer in its range
sjacert_cli_test(seed_negative CODE 2 ARGS simulate --case 1 --seed -1
  STDERR "--seed: -1 must be an integer in \\[0, 9223372036854775807\\]")
sjacert_cli_test(seed_beyond_64_bits CODE 2 ARGS montecarlo --cases 1 --seed 18446744073709551616
  STDERR "--seed: 18446744073709551616 must be an integer in \\[0, 9223372036854775807\\]")
sjacert_cli_test(seed_exponent CODE 2 ARGS montecarlo --cases 1 --seed 1e23 STDERR "--seed: '1e23' is not an integer")
sjacert_cli_test(cases_exponent CODE 2 ARGS montecarlo --cases 1e3 STDERR "--cases: '1e3' is not an integer")
# "010" is ten (strtoull in base 0 reads it as octal 8), and the largest seed a file can hold is accepted.
sjacert_cli_test(seed_leading_zero CODE 0 ARGS montecarlo --cases 1 --seed 010 --json STDOUT "\"seed\": 10,")
sjacert_cli_test(seed_largest CODE 0 ARGS montecarlo --cases 1 --seed 9223372036854775807 --json
  STDOUT "\"seed\": 9223372036854775807,")
# A seed beyond TOML's 64-bit integers names the file, line and key (toml++ fails to parse it).
file(WRITE ${SJACERT_CLI_DATA}/seed_beyond_64_bits.toml "[montecarlo]\ncases = 2\nseed = 18446744073709551616\n")
sjacert_cli_test(toml_seed_beyond_64_bits CODE 2 ARGS montecarlo --preset bantam --config ${D}/seed_beyond_64_bits.toml
  STDERR "seed_beyond_64_bits.toml:3: montecarlo.seed: 18446744073709551616 is outside the range of a TOML integer")
file(WRITE ${SJACERT_CLI_DATA}/inline_beyond_64_bits.toml
  "[reference]\ninput = { kind = \"step\", amplitude = 99999999999999999999 }\n")
sjacert_cli_test(toml_inline_beyond_64_bits CODE 2 ARGS simulate --preset bantam --config ${D}/inline_beyond_64_bits.toml
  STDERR "inline_beyond_64_bits.toml:2: reference.input.amplitude: 99999999999999999999 is outside")
# Derived values are checked finite: beta = margin x beta_required, the scaled k_s.
sjacert_cli_test(beta_margin_overflow CODE 2 ARGS region --beta-margin 1e308 --ks-scale 1:1:1 --no-basin
  STDERR "--beta-margin = 1e\\+308: times beta_required .* is inf, not a finite gain")
sjacert_cli_test(ks_scale_overflow CODE 2 ARGS region --ks-scale 1:1e308:2 --no-basin
  STDERR "--ks-scale 1:1e308:2: the last scale b = 1e\\+308 times k_s .* is not a finite number")
# The printed replay repeats the deviation to the last digit (it was rounded to 6).
sjacert_cli_test(replay_deviation_digits CODE 0 ARGS montecarlo --cases 2 --deviation 0.123456789
  STDOUT "--deviation 0.123456789\\)")

# --- a subnormal or an underflow is bad input naming the option (it ended in "internal error: stod")
foreach(cmd montecarlo simulate optimize)
  set(extra)
  if(cmd STREQUAL simulate)
    set(extra --case 0)
  endif()
  sjacert_cli_test(subnormal_deviation_${cmd} CODE 2 ARGS ${cmd} ${extra} --deviation 1e-320
    STDERR "--deviation: 1e-320 is below the smallest normal double")
endforeach()
sjacert_cli_test(subnormal_beta_margin CODE 2 ARGS region --beta-margin 1e-320
  STDERR "--beta-margin: 1e-320 is below the smallest normal double")
sjacert_cli_test(underflow_deviation CODE 2 ARGS certify --deviation 1e-400 STDERR "--deviation: 1e-400 is too small")

# --- work is announced and bounded (cli/work.hpp; the memory budget SJACERT_MEMORY_BUDGET)
sjacert_cli_test(montecarlo_memory_budget CODE 2 ARGS montecarlo --cases 10000000
  STDERR "--cases: 10000000 cases .* would need about .* GB of memory, above the memory budget of 4 GB \\(SJACERT_MEMORY_BUDGET\\)")
sjacert_cli_test(optimize_memory_budget CODE 2 ARGS optimize --validate-cases 10000000 --out ${O}/out_opt_budget
  STDERR "--validate-cases: .* would need about .* GB of memory, above the memory budget" NO_DIR ${O}/out_opt_budget)
sjacert_cli_test(region_memory_budget CODE 2 ARGS region --ks-scale 1:1e6:10000
  STDERR "--ks-scale: 10000 scales .* above the memory budget")
# A smaller budget refuses what the default allows (a run that finishes in a second otherwise).
sjacert_cli_test(budget_from_environment CODE 2 ARGS montecarlo --cases 2000
  STDERR "--cases: 2000 cases .* above the memory budget of 1 MB \\(SJACERT_MEMORY_BUDGET\\)")
sjacert_cli_test(bench_data_memory_budget CODE 2 ARGS bench-data --points 100000 --out ${O}/bench_budget.csv
  STDERR "--points: 6 arrays x 100000 samples would need about .* MB of memory, above the memory budget of 1 MB")
sjacert_cli_test(budget_not_a_size CODE 2 ARGS montecarlo --cases 2
  STDERR "SJACERT_MEMORY_BUDGET: 'lots' is not a memory size")
set_tests_properties(cli.budget_from_environment cli.bench_data_memory_budget PROPERTIES ENVIRONMENT SJACERT_MEMORY_BUDGET=1M)
set_tests_properties(cli.budget_not_a_size PROPERTIES ENVIRONMENT SJACERT_MEMORY_BUDGET=lots)
# A long run says so, with the option that shortens it, before it starts (stopped after 5 s).
sjacert_cli_test(envelope_announced CODE timeout KILL_AFTER 5 ARGS envelope --samples 1000000000
  STDERR "^sjacert envelope: a large run: 13 levels x 1000000000 samples .*about .* h .*fewer --samples")
sjacert_cli_test(design_announced CODE timeout KILL_AFTER 5 ARGS design --allocation --no-validate --evaluations 10000000
  STDERR "^sjacert design: a large run: .*about .* h .*fewer --evaluations")
sjacert_cli_test(region_announced CODE timeout KILL_AFTER 5 ARGS region --directions 100000
  STDERR "^sjacert region: a large run: 13 scales x 200000 basin searches.*fewer --directions")
sjacert_cli_test(optimize_announced CODE timeout KILL_AFTER 5 ARGS optimize --train-cases 1000000
  STDERR "^sjacert optimize: a large run: 300 evaluations x 1000000 training cases.*fewer --train-cases")

# --- usage: the command list, "did you mean", ranges that --help states and options that change nothing
sjacert_cli_test(help_lists_commands CODE 0 ARGS help STDOUT "simulate.*montecarlo.*certify.*review")
sjacert_cli_test(help_of_a_command CODE 0 ARGS help certify STDOUT "--max-boxes")
sjacert_cli_test(misspelt_command CODE 2 ARGS certfy
  STDERR "'certfy' is not a command \\(did you mean 'certify'\\?\\); the commands are presets, .*review")
sjacert_cli_test(misspelt_option CODE 2 ARGS montecarlo --thread 1
  STDERR "montecarlo: unknown option '--thread' \\(did you mean '--threads'\\?\\)")
sjacert_cli_test(budget_range_advertised CODE 0 ARGS optimize --help STDOUT "--budget INT:\\[3 \\(2 with one stage\\), 10000000\\]")
sjacert_cli_test(budget_two_stages CODE 2 ARGS optimize --budget 2
  STDERR "--budget = 2: must be >= 3 with a global and a local stage")
sjacert_cli_test(merge_force_without_out CODE 2 ARGS merge --force ${D}/no_such_shard.json STDERR "--force: needs --out")
sjacert_cli_test(optimize_seed_deterministic CODE 2 ARGS optimize --algorithm none+cobyla --seed 3
  STDERR "--seed: none\\+cobyla is deterministic")
sjacert_cli_test(region_directions_without_basin CODE 2 ARGS region --directions 3 --no-basin
  STDERR "--directions excludes --no-basin")
sjacert_cli_test(region_one_step_two_scales CODE 2 ARGS region --ks-scale 1:10:1
  STDERR "--ks-scale 1:10:1: one step is the scale a alone: b = 10 would change nothing")
sjacert_cli_test(design_seed_without_validation CODE 2 ARGS design --no-validate --seed 3 STDERR "--no-validate excludes --seed")
sjacert_cli_test(design_evaluations_orderings CODE 2 ARGS design --orderings --evaluations 10
  STDERR "--evaluations: only with the allocation search")
# An amplitude with reference.input.kind = "zero" changes nothing: a warning naming file, line and key.
file(WRITE ${SJACERT_CLI_DATA}/zero_input_amplitude.toml "[reference]\ninput = { kind = \"zero\", amplitude = 2.0 }\n")
sjacert_cli_test(zero_input_amplitude CODE 0 ARGS simulate --preset bantam --config ${D}/zero_input_amplitude.toml
  STDERR "^sjacert: warning: .*zero_input_amplitude.toml:2: reference.input.amplitude = 2: not used with reference.input.kind = \"zero\"")
# kind = "zero" over the preset's sine: the preset's amplitude is not the file's doing (no warning),
# and show-config writes the kind alone (so that its output reads back without a warning).
file(WRITE ${SJACERT_CLI_DATA}/zero_input.toml "[reference]\ninput = { kind = \"zero\" }\n")
sjacert_cli_test(zero_input_no_warning CODE 0 ARGS simulate --preset bantam --config ${D}/zero_input.toml STDERR "^$")
sjacert_cli_test(zero_input_written_alone CODE 0 ARGS show-config --preset bantam --config ${D}/zero_input.toml
  STDOUT "\ninput = { kind = \"zero\" }\n")
# The printed replay command repeats every --preset and --config, and reproduces the case;
# simulate --case says which study it replays.
file(WRITE ${SJACERT_CLI_DATA}/replay_layer.toml "[montecarlo]\nseed = 7\n[simulation]\nhorizon = 5.0\n")
add_test(NAME cli.replay_reproduces_case
  COMMAND ${CMAKE_COMMAND} "-DEXE=$<TARGET_FILE:sjacert>" -DLAYER=${D}/replay_layer.toml
          -P ${CMAKE_CURRENT_SOURCE_DIR}/replay_check.cmake)
set_tests_properties(cli.replay_reproduces_case PROPERTIES LABELS cli TIMEOUT 300)
sjacert_cli_test(replay_names_study CODE 0 ARGS simulate --preset bantam-b33 --config ${D}/replay_layer.toml --case 2
  STDOUT "^replay of Monte Carlo case 2 of the study of seed 7 \\(the configuration's\\) over the box of the configuration's \\[uncertainty\\], configuration preset:bantam-b33 \\+ .*replay_layer.toml\n")

# --- every --help ends with two examples that run as written and the exit-code table
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME cli.help_examples_run
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/help_examples.py $<TARGET_FILE:sjacert>
                   ${O}/help_examples)
  set_tests_properties(cli.help_examples_run PROPERTIES LABELS "cli;slow" TIMEOUT 900)
endif()

# --- init: a scenario of the user's shape that reads back and runs, citing no source
sjacert_cli_test(init_one_state CODE 0 ARGS init --states 1 --arrays 1 STDOUT "PLACEHOLDER.*\\[plant\\]")
sjacert_cli_test(init_three_by_four CODE 0 ARGS init --states 3 --arrays 4
  STDOUT "B = \\[\\[1.0, 0.0, 0.0, 1.0\\],")
sjacert_cli_test(init_fewer_arrays_than_states CODE 2 ARGS init --states 3 --arrays 2
  STDERR "--arrays = 2: must lie in \\[states = 3, 64\\]")
sjacert_cli_test(init_zero_states CODE 2 ARGS init --states 0 --arrays 2 STDERR "--states = 0: must lie in \\[1, 64\\]")
sjacert_cli_test(settings_table CODE 0 ARGS show-config --settings-table
  STDOUT "\\| `simulation.step` \\| number \\| 0.001 \\| > 0 \\| s \\|")

# --- margins: an unstable linear part is a negative verdict; a bad option is bad input
sjacert_cli_test(margins_frequencies_too_few CODE 2 ARGS margins --frequencies 5 STDERR "--frequencies")
# --- robustness: a configured sample period beyond the largest one is a negative verdict; a
#     negative delay is bad input naming the key
sjacert_cli_test(robustness_slow_computer CODE 1 ARGS robustness --config ${D}/sampled_slow.toml --cases 2 --bisections 2
  STDOUT "configured: sample period 0.05 s, delay 0 s: 0 of 2 cases converge")
sjacert_cli_test(robustness_negative_delay CODE 2 ARGS simulate --config ${D}/sampled_negative.toml
  STDERR "controller.delay = -0.01: must be >= 0")
# --- a wide aircraft (3 states, 17 arrays): designed and optimized (a verdict, not an internal
#     error), its certify says the corners are skipped,
#     the region's box points say that no vertex is among them; 33 arrays are beyond the interval
#     analysis, named before any work
add_test(NAME cli.wide_aircraft
         COMMAND sh -c "'$<TARGET_FILE:sjacert>' init --states 3 --arrays 17 > '${O}/wide.toml' && \
'$<TARGET_FILE:sjacert>' design --config '${O}/wide.toml' --orderings --no-validate > '${O}/wide_design.txt'; \
echo \"design exit $?\"; grep '^best:' '${O}/wide_design.txt'; \
'$<TARGET_FILE:sjacert>' certify --config '${O}/wide.toml' | grep 'corners method'; \
'$<TARGET_FILE:sjacert>' optimize --config '${O}/wide.toml' > '${O}/wide_optimize.txt' 2>&1; echo \"optimize exit $?\"; \
'$<TARGET_FILE:sjacert>' region --config '${O}/wide.toml' --ks-scale 1:1:1 --no-basin | grep 'NO vertex' | head -1; \
'$<TARGET_FILE:sjacert>' init --states 3 --arrays 33 > '${O}/wider.toml' && \
'$<TARGET_FILE:sjacert>' design --config '${O}/wider.toml' --orderings --no-validate 2>&1; echo \"design exit $?\"")
set_tests_properties(cli.wide_aircraft PROPERTIES LABELS cli TIMEOUT 300
  PASS_REGULAR_EXPRESSION "design exit 0\nbest: as given with p\\* = [0-9.]+ \\(verified\\), order 0,1,2\n\\(the corners method is skipped: 2\\^17 vertices are too many \\(it runs up to 16 arrays\\)\\)\noptimize exit [01]\nbox points: 256 uniform points and NO vertex[^\n]*\n[^\n]*plant.B: 3 states and 33 arrays: the rigorous box analysis supports n <= 6 states and m <= 32 arrays\ndesign exit 2")
# --- falsify: the worst case replays from its layer to the last bit, for every measure
if(Python3_Interpreter_FOUND)
  add_test(NAME cli.falsify_replay COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/falsify_replay_check.py
                                           $<TARGET_FILE:sjacert> ${PROJECT_SOURCE_DIR}/tests/golden/small_2x4.toml
                                           ${O}/falsify)
  set_tests_properties(cli.falsify_replay PROPERTIES LABELS cli TIMEOUT 300)
endif()
# --- montecarlo --jsonl: the study and every case line by line, as --json gives them
if(Python3_Interpreter_FOUND)
  add_test(NAME cli.montecarlo_jsonl COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/jsonl_check.py
                                             $<TARGET_FILE:sjacert>)
  set_tests_properties(cli.montecarlo_jsonl PROPERTIES LABELS cli TIMEOUT 300 WORKING_DIRECTORY ${O})
endif()
# --- provenance: a preset's note follows its value (fingerprint), the user's changes are the user's
if(Python3_Interpreter_FOUND)
  add_test(NAME cli.provenance COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/provenance_check.py
                                       $<TARGET_FILE:sjacert> ${O}/provenance)
  set_tests_properties(cli.provenance PROPERTIES LABELS cli TIMEOUT 300)
endif()
