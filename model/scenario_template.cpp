#include "model/scenario_template.hpp"

#include <fmt/format.h>

#include "model/input_error.hpp"
#include "model/settings.hpp"
#include "model/validation.hpp"

namespace sjacert {

namespace {

/// "# <doc>.\n# <type>[, <unit>][, <range>]; default <default>.\n"
std::string describe(const SettingDescription& s, bool placeholder) {
  std::string line = fmt::format("# {}{}.\n# {}", placeholder ? "PLACEHOLDER (replace with your aircraft's): " : "",
                                 s.doc, type_text(s));
  if (!s.unit.empty()) line += fmt::format(", {}", s.unit);
  if (const std::string r = s.range.text(); !r.empty()) line += fmt::format(", {}", r);
  return line + fmt::format("; default {}.\n", s.default_value);
}

}  // namespace

Configuration scenario_template(int states, int arrays) {
  if (states < 1 || states > 64) fail_constraint("", "states", std::to_string(states), "must lie in [1, 64]");
  if (arrays < states || arrays > 64)
    fail_constraint("", "arrays", std::to_string(arrays),
                    fmt::format("must lie in [states = {}, 64] (the allocation inverts B_hat, which needs rank n, so "
                                "at least as many arrays as states)",
                                states));
  const Eigen::Index n = states, m = arrays;
  Configuration c;
  Scenario& s = c.scenario;
  s.name = "my-aircraft";
  s.description = fmt::format("{} states, {} SJA arrays (from sjacert init)", n, m);
  s.source = "sjacert init";
  // A stable diagonal plant whose every array moves one state: B = [I I ...] cut to m columns.
  s.A = -Eigen::MatrixXd::Identity(n, n);
  s.B = Eigen::MatrixXd::Zero(n, m);
  for (Eigen::Index j = 0; j < m; ++j) s.B(j % n, j) = 1.0;
  s.B_hat = s.B;
  s.theta_hat.theta1 = Eigen::VectorXd::Constant(m, 30.0);
  s.theta_hat.theta2 = Eigen::VectorXd::Constant(m, 15.0);
  s.theta_true = s.theta_hat;
  // The arrays' physical limits: the simulations report their peaks against them.
  s.u_limit = Eigen::VectorXd::Constant(m, 30.0);
  s.v_limit = Eigen::VectorXd::Constant(m, 100.0);
  s.reference.A_m = -2.0 * Eigen::MatrixXd::Identity(n, n);
  s.reference.B_m = Eigen::VectorXd::Zero(n);
  s.reference.B_m(0) = 1.0;
  s.gust.enabled = false;
  s.gains.k_s = Eigen::VectorXd::Ones(n);
  s.gains.beta = Eigen::VectorXd::Ones(n);
  s.gains.gamma = 1.0;
  s.uncertainty.theta1 = RelativeBounds::symmetric(Eigen::VectorXd::Constant(m, 0.1));
  s.uncertainty.theta2 = RelativeBounds::symmetric(Eigen::VectorXd::Constant(m, 0.1));
  s.x0 = Eigen::VectorXd::Constant(n, 0.1);
  s.xm0 = Eigen::VectorXd::Zero(n);

  // The model's values are the user's to give; the run settings are defaults that work.
  const auto placeholder = [](std::string_view key) {
    for (std::string_view table : {"plant.", "sja.", "reference.", "gains.", "uncertainty.", "initial."})
      if (key.substr(0, table.size()) == table) return key != "uncertainty.source";
    return false;
  };
  std::string input_comment;
  for (const SettingDescription& d : settings()) {
    const std::string key(d.key);
    if (key.rfind("reference.input.", 0) == 0) {
      input_comment += fmt::format("# {}: {}; {}{}.\n", key.substr(16), d.doc, type_text(d),
                                   d.unit.empty() ? std::string() : ", " + std::string(d.unit));
      continue;
    }
    c.comments[key] = describe(d, placeholder(key));
  }
  c.comments["[reference.input]"] = "# The reference command delta(t) (PLACEHOLDER):\n" + input_comment;
  c.comments["gust.enabled"] =
      describe(*find_setting("gust.enabled"), false) +
      "# To model a 1-cosine gust set enabled = true and give U_ds (m/s), H (m), V0 (m/s), onset (s) and\n"
      "# direction (n entries: how the gust enters each state equation).\n";
  c.comments[""] = fmt::format(
      "# A scenario for {} states and {} synthetic jet actuator arrays, written by sjacert init.\n"
      "# Every value marked PLACEHOLDER is a stand-in of the right shape: replace it with your aircraft's\n"
      "# (a matrix may come from a file: A = {{ file = \"plant.npz\", name = \"A\" }}, also .npy, .mat, .csv).\n"
      "# The run settings below the model are the defaults. `sjacert analyze --config FILE` checks the\n"
      "# conditions at the estimate, `sjacert review --config FILE --out DIR` runs the whole review.\n",
      n, m);
  return c;
}

}  // namespace sjacert
