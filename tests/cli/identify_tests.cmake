# identify / bench-data (issue 10): exit 0 identified, 1 not identifiable (or no box), 2 bad input
# (one line naming file and line, or the option), 3 output that cannot be written.

# Bad bench files, written here: small hand-made tables (arbitrary values, not the paper's).
function(sjacert_bench_csv file text)
  file(WRITE ${SJACERT_CLI_DATA}/${file} "${text}")
endfunction()
# Six arrays of three samples each: u = 10 - 20/v + small deviations.
set(_rows "")
foreach(a 1 2 3 4 5 6)
  string(APPEND _rows "${a},2,0.1\n${a},4,4.9\n${a},8,7.6\n")
endforeach()
sjacert_bench_csv(bench_nonnumber.csv "array,v,u\n1,2,0.1\n1,4,abc\n")
sjacert_bench_csv(bench_nonpositive_v.csv "array,v,u\n1,2,0.1\n1,-4,4.9\n")
sjacert_bench_csv(bench_array_range.csv "array,v,u\n1,2,0.1\n7,4,4.9\n")
sjacert_bench_csv(bench_fields.csv "array,v,u\n1,2,0.1\n1,4\n")
sjacert_bench_csv(bench_no_u.csv "array,v\n1,2\n")
string(REPLACE "2,2,0.1\n2,4,4.9\n2,8,7.6\n" "2,2,3.1\n2,2,3.0\n2,2,2.9\n2,2,3.05\n" _one_voltage "${_rows}")
sjacert_bench_csv(bench_one_voltage.csv "array,v,u\n${_one_voltage}")
# The too-few case: array 6 loses two of its samples.
string(REPLACE "6,4,4.9\n6,8,7.6\n" "" _short "${_rows}")
sjacert_bench_csv(bench_short.csv "array,v,u\n${_short}")

sjacert_cli_test(bench_data_out CODE 0 ARGS bench-data --seed 4 --outliers 0.1 --points 30 --out ${O}/bench_ok.csv
  STDOUT "6 arrays x 30 samples" HAS_FILES bench_ok.csv)
set_tests_properties(cli.bench_data_out PROPERTIES FIXTURES_SETUP bench_csv)
sjacert_cli_test(bench_data_bad_points CODE 2 ARGS bench-data --points 2 --out ${O}/bench_bad.csv STDERR "--points = 2: must be at least 3")
sjacert_cli_test(bench_data_bad_outliers CODE 2 ARGS bench-data --outliers 1.5 --out ${O}/bench_bad.csv STDERR "--outliers")
sjacert_cli_test(bench_data_no_out CODE 2 ARGS bench-data STDERR "--out")

sjacert_cli_test(identify_bench_outputs CODE 0
  ARGS identify --bench ${O}/bench_ok.csv --loss cauchy --out ${O}/out_identify --force --box-out ${O}/out_box/box.toml
  STDOUT "status: identified" HAS_FILES out_identify/identification.json out_identify/identify_array1.svg
  out_identify/identify_array6.svg out_box/box.toml)
sjacert_cli_test(identify_bench_json CODE 0 ARGS identify --bench ${O}/bench_ok.csv --loss huber --level 0.9 --json
  STDOUT "\"identifiable\": true")
sjacert_cli_test(identify_bench_eiv CODE 0 ARGS identify --bench ${O}/bench_ok.csv --variance-ratio 0.5 --json
  STDOUT "bench_errors_in_variables")
sjacert_cli_test(identify_box_unwritable CODE 3 ARGS identify --bench ${O}/bench_ok.csv --box-out ${O}/bench_ok.csv/box.toml
  STDERR "--box-out .*bench_ok.csv/box.toml")
set_tests_properties(cli.identify_bench_outputs cli.identify_bench_json cli.identify_bench_eiv cli.identify_box_unwritable
  PROPERTIES FIXTURES_REQUIRED bench_csv)

sjacert_cli_test(identify_no_data CODE 2 ARGS identify STDERR "--bench/--flight: give exactly one data file")
sjacert_cli_test(identify_two_data CODE 2 ARGS identify --bench a.csv --flight b.csv STDERR "--bench/--flight")
sjacert_cli_test(identify_missing_file CODE 2 ARGS identify --bench ${D}/nope.csv STDERR "nope.csv: cannot open file")
sjacert_cli_test(identify_bad_loss CODE 2 ARGS identify --bench ${D}/bench_one_voltage.csv --loss nope
  STDERR "--loss: unknown loss 'nope' \\(expected none, huber or cauchy\\)")
sjacert_cli_test(identify_bad_level CODE 2 ARGS identify --bench ${D}/bench_one_voltage.csv --level 1.5
  STDERR "--level = 1.5: must lie strictly between 0 and 1")
sjacert_cli_test(identify_scale_without_loss CODE 2 ARGS identify --bench ${D}/bench_one_voltage.csv --loss-scale 0.1
  STDERR "--loss-scale: needs --loss huber or --loss cauchy")
sjacert_cli_test(identify_loss_on_flight CODE 2 ARGS identify --flight ${D}/nope.csv --loss huber STDERR "--loss: only for --bench")
sjacert_cli_test(identify_theta2_on_bench CODE 2 ARGS identify --bench ${D}/nope.csv --theta2 hold STDERR "--theta2: only for --flight")
sjacert_cli_test(identify_csv_nonnumber CODE 2 ARGS identify --bench ${D}/bench_nonnumber.csv --out ${O}/out_id_bad
  STDERR "bench_nonnumber.csv:3: column 'u': 'abc' is not a number" NO_DIR ${O}/out_id_bad)
sjacert_cli_test(identify_csv_nonpositive_v CODE 2 ARGS identify --bench ${D}/bench_nonpositive_v.csv
  STDERR "bench_nonpositive_v.csv:3: column 'v': -4 must be positive")
sjacert_cli_test(identify_csv_array_range CODE 2 ARGS identify --bench ${D}/bench_array_range.csv
  STDERR "bench_array_range.csv:3: column 'array': 7 is not an array index \\(an integer from 1 to 6\\)")
sjacert_cli_test(identify_csv_fields CODE 2 ARGS identify --bench ${D}/bench_fields.csv
  STDERR "bench_fields.csv:3: expected 3 fields \\(as in the header\\), got 2")
sjacert_cli_test(identify_csv_missing_column CODE 2 ARGS identify --bench ${D}/bench_no_u.csv
  STDERR "bench_no_u.csv: missing required column 'u'")
sjacert_cli_test(identify_csv_too_few CODE 2 ARGS identify --bench ${D}/bench_short.csv
  STDERR "bench_short.csv: array 6: 1 sample \\(line 17\\), at least 3 are needed")
sjacert_cli_test(identify_one_voltage CODE 1 ARGS identify --bench ${D}/bench_one_voltage.csv --box-out ${O}/out_nobox/box.toml
  STDOUT "not_identifiable.*theta1\\[2\\].*nothing written" NO_DIR ${O}/out_nobox)

# Flight logs: the time series that simulate writes.
sjacert_cli_test(identify_flight_log CODE 0 ARGS simulate --out ${O}/out_flightlog --force HAS_FILES out_flightlog/simulation.csv)
set_tests_properties(cli.identify_flight_log PROPERTIES FIXTURES_SETUP flight_log)
sjacert_cli_test(identify_flight_theta2 CODE 1 ARGS identify --flight ${O}/out_flightlog/simulation.csv
  STDOUT "status: not_identifiable - .*theta2\\[1\\], theta2\\[2\\]")
sjacert_cli_test(identify_flight_held CODE 0
  ARGS identify --flight ${O}/out_flightlog/simulation.csv --theta2 hold --box-out ${O}/out_flight_box/box.toml
  STDOUT "status: identified" HAS_FILES out_flight_box/box.toml)
sjacert_cli_test(identify_flight_bad_choice CODE 2 ARGS identify --flight ${O}/out_flightlog/simulation.csv --theta2 bogus
  STDERR "--theta2: unknown choice 'bogus' \\(expected fit or hold\\)")
set_tests_properties(cli.identify_flight_theta2 cli.identify_flight_held cli.identify_flight_bad_choice
  PROPERTIES FIXTURES_REQUIRED flight_log)

# The box round-trips through --config layered over the preset (show-config carries every
# number; certify accepts it and says where the box came from).
add_test(NAME cli.identify_box_roundtrip
  COMMAND ${CMAKE_COMMAND} "-DEXE=$<TARGET_FILE:sjacert>" -DWORKDIR=${O}/box_roundtrip -DCERTIFY_NAMES_SOURCE=ON
          -P ${CMAKE_CURRENT_SOURCE_DIR}/box_roundtrip.cmake)
set_tests_properties(cli.identify_box_roundtrip PROPERTIES LABELS cli TIMEOUT 300)

# --- issue 20: boxes that cover the truth, bounded work, clean messages.
set(_corpus ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/csv_readers)
# Item 1: on the tool's own logs of every preset, at the finest, the default and a coarse record
# interval, the box covers the true theta or the command exits 1 and says why; stderr stays
# empty (no solver log) and JSON messages carry no address and no nan.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME cli.identify_covers_truth
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/identify_check.py $<TARGET_FILE:sjacert>
            ${O}/identify_coverage)
  set_tests_properties(cli.identify_covers_truth PROPERTIES LABELS cli TIMEOUT 600)
endif()
# A log of the other preset's aircraft (B(3,3) ten times smaller) is rejected by its residuals.
sjacert_cli_test(identify_flight_log_b33 CODE 0 ARGS simulate --preset bantam-b33 --out ${O}/out_flightlog_b33 --force
  HAS_FILES out_flightlog_b33/simulation.csv)
set_tests_properties(cli.identify_flight_log_b33 PROPERTIES FIXTURES_SETUP flight_log_b33)
sjacert_cli_test(identify_flight_wrong_model CODE 1
  ARGS identify --preset bantam --flight ${O}/out_flightlog_b33/simulation.csv --theta2 hold --box-out ${O}/out_wrong_box/box.toml
  STDOUT "status: model_rejected - the residuals reject the model.*nothing written" NO_DIR ${O}/out_wrong_box)
set_tests_properties(cli.identify_flight_wrong_model PROPERTIES FIXTURES_REQUIRED flight_log_b33)
# Item 8: the status and the identifiability line agree (a log 0.5 s apart: theta1 at its bound).
file(WRITE ${D}/record_0.5.toml "[simulation]\nrecord_interval = 0.5\n")
sjacert_cli_test(identify_flight_log_coarse CODE 0 ARGS simulate --preset bantam --config ${D}/record_0.5.toml --out ${O}/out_flightlog_coarse
  --force HAS_FILES out_flightlog_coarse/simulation.csv)
set_tests_properties(cli.identify_flight_log_coarse PROPERTIES FIXTURES_SETUP flight_log_coarse)
sjacert_cli_test(identify_status_agrees CODE 1
  ARGS identify --flight ${O}/out_flightlog_coarse/simulation.csv --theta2 hold
  STDOUT "status: not_identifiable - [^\n]*\n.*\nidentifiability: [^\n]*without an interval: theta1")
set_tests_properties(cli.identify_status_agrees PROPERTIES FIXTURES_REQUIRED flight_log_coarse)
# Item 8: CSV values are capped at 1e12 as configuration values, 1/v too; a NUL is named with its
# line and never cuts the message; control bytes are quoted as \xNN; samples 1e9 s apart are
# refused before any work, naming the line (each was accepted or garbled before).
sjacert_cli_test(identify_csv_huge_value CODE 2 ARGS identify --flight ${_corpus}/flight_huge_value.csv --theta2 hold
  STDERR "flight_huge_value.csv:3: column 'x1': 1e\\+308 exceeds the largest accepted magnitude 1000000000000")
sjacert_cli_test(identify_csv_tiny_v CODE 2 ARGS identify --flight ${_corpus}/flight_tiny_v.csv --theta2 hold
  STDERR "flight_tiny_v.csv:3: column 'v1': 1e-300 is below 1e-12")
sjacert_cli_test(identify_csv_nul CODE 2 ARGS identify --flight ${_corpus}/flight_nul.csv --theta2 hold
  STDERR "flight_nul.csv:3: contains a NUL byte \\(at character 11\\): not a text CSV file\n")
sjacert_cli_test(identify_csv_control_bytes CODE 2 ARGS identify --flight ${_corpus}/flight_control_bytes.csv
  STDERR "flight_control_bytes.csv:3: column 'x1': '0.09\\\\x1b\\[2J\\\\x01' is not a number\n")
sjacert_cli_test(identify_flight_gap CODE 2 ARGS identify --flight ${_corpus}/flight_gap.csv --theta2 hold
  STDERR "flight_gap.csv:4: the log needs [^ ]+ integration steps .*more than simulation.max_steps = 10000000")
sjacert_bench_csv(bench_tiny_v.csv "array,v,u\n1,1e-300,0.1\n")
sjacert_cli_test(identify_bench_tiny_v CODE 2 ARGS identify --bench ${D}/bench_tiny_v.csv --json
  STDERR "bench_tiny_v.csv:2: column 'v': 1e-300 is below 1e-12")
