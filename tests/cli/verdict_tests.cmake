# One verdict vocabulary for analyze and certify (README "Verdicts"): CERTIFIED (exit 0) only
# when every condition of Theorem 1 is proven — the S*T minors (20), dominance (21), the beta
# bound (33) with zeta bounded rigorously in time, and (46) at the configured k_s — at the point
# or over the whole box; NOT CERTIFIED (exit 1) when one is refuted.  The one-state loop of
# scenarios/one_state.toml has closed forms: epsilon = 1 (n = 1), rho2 = 1, (46) iff k_s > 0.25.
set(V ${CMAKE_CURRENT_SOURCE_DIR}/scenarios)
sjacert_cli_test(verdict_one_state_certified CODE 0 ARGS certify --config ${V}/one_state.toml
  STDOUT "verdict: CERTIFIED over the whole box \\(proven: minors \\(20\\), dominance \\(21\\), beta \\(33\\), \\(46\\)\\)")
sjacert_cli_test(verdict_one_state_point_certified CODE 0 ARGS analyze --config ${V}/one_state.toml
  STDOUT "verdict: CERTIFIED at this point")
# n = 1: the dominance margin is 1 in every arithmetic, so the verified beta bound is the
# point's ~2 and beta = 0.001 fails over the box as at theta_hat (it was once "CERTIFIED").
sjacert_cli_test(verdict_one_state_beta_fails CODE 1 ARGS certify --config ${V}/one_state.toml --config ${V}/beta_small.toml
  STDOUT "epsilon +verified +1 +1 +PROVEN.*verdict: NOT CERTIFIED over the box \\(proven: minors \\(20\\), dominance \\(21\\), \\(46\\); refuted: beta \\(33\\)\\)")
sjacert_cli_test(verdict_one_state_point_beta_fails CODE 1 ARGS analyze --config ${V}/one_state.toml --config ${V}/beta_small.toml
  STDOUT "verdict: NOT CERTIFIED at this point")
# (46) is part of the box verdict: k_s = 0.1 fails it at every point, W > 0 still holds.
sjacert_cli_test(verdict_one_state_ks_fails CODE 1 ARGS certify --config ${V}/one_state.toml --config ${V}/ks_small.toml
  STDOUT "refuted: \\(46\\)\\); every condition holds with W > 0 in place of \\(46\\)")
sjacert_cli_test(verdict_one_state_ks_json CODE 1 ARGS certify --config ${V}/one_state.toml --config ${V}/ks_small.toml --json
  STDOUT "\"verdict\": \"not_certified\"")
# bantam: (46) at the paper's k_s is refuted over the box, as dominance and beta are.
sjacert_cli_test(verdict_bantam_box CODE 1 ARGS certify
  STDOUT "verdict: NOT CERTIFIED over the box \\(proven: minors \\(20\\); refuted: dominance \\(21\\), beta \\(33\\), \\(46\\)\\)")
