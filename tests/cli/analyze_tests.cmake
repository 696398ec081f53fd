# `sjacert analyze`: exit 0 when the point is certified, 1 when it is not, 2 with a one-line
# message naming the option for bad input.  Included from tests/cli/CMakeLists.txt (uses
# sjacert_cli_test, ${D} = the generated bad-input files).
sjacert_cli_test(analyze_text CODE 1 ARGS analyze STDOUT "S\\*T decomposition.*verdict: NOT CERTIFIED at this point")
sjacert_cli_test(analyze_json CODE 1 ARGS analyze --json
  STDOUT "\"certified\": false.*\"decomposition\": {.*\"exists\": true.*\"dominance\": {.*\"epsilon\"")
sjacert_cli_test(analyze_b33_deviation CODE 1 ARGS analyze --preset bantam-b33 --deviation 0.1,-0.1,0.2,0,0.05,-0.3
  STDOUT "verdict: NOT CERTIFIED at this point")
sjacert_cli_test(analyze_theta CODE 1 ARGS analyze --theta1 30,30,30,30,20,20 --theta2 14,14,12,12,10,10 --json
  STDOUT "\"theta_star\"")
sjacert_cli_test(analyze_deviation_length CODE 2 ARGS analyze --deviation 0.1,0.2
  STDERR "--deviation: expected 6 entries \\(one per SJA array\\), got 2")
sjacert_cli_test(analyze_deviation_minus_100 CODE 2 ARGS analyze --deviation 0,0,-1,0,0,0
  STDERR "--deviation: entry 3 is -1, a deviation of -100 % or less")
sjacert_cli_test(analyze_deviation_not_number CODE 2 ARGS analyze --deviation 0,0,abc,0,0,0
  STDERR "--deviation: 'abc' is not a number")
sjacert_cli_test(analyze_theta_length CODE 2 ARGS analyze --theta1 1,2,3 --theta2 1,2,3,4,5,6
  STDERR "--theta1: expected 6 entries")
sjacert_cli_test(analyze_theta_nonpositive CODE 2 ARGS analyze --theta1 1,2,3,4,5,6 --theta2 1,2,0,4,5,6
  STDERR "--theta2: entry 3 is 0; SJA parameters must be positive")
sjacert_cli_test(analyze_theta_needs_both CODE 2 ARGS analyze --theta1 1,2,3,4,5,6 STDERR "--theta2")
sjacert_cli_test(analyze_singular_B CODE 2 ARGS analyze --config ${D}/singular_B.toml
  STDERR "singular_B.toml: plant.B_hat: rank-deficient")
# A scalar loop whose every condition holds: exit 0.
file(WRITE ${SJACERT_CLI_DATA}/scalar_certified.toml "[scenario]\nname = \"scalar\"\n[plant]\nA = [[-1.0]]\nB = [[2.0]]\n\
[sja]\ntheta1_hat = [10.0]\ntheta2_hat = [5.0]\n[reference]\nA_m = [[-2.0]]\nB_m = [1.0]\n\
[gains]\nk_s = [0.5]\nbeta = [100.0]\ngamma = 1.0\n[initial]\nx0 = [0.0]\n")
sjacert_cli_test(analyze_certified CODE 0 ARGS analyze --config ${D}/scalar_certified.toml STDOUT "verdict: CERTIFIED at this point")
