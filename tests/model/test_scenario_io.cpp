#include <catch2/catch.hpp>

#include <regex>
#include <string>

#include "model/input_error.hpp"
#include "model/scenario_io.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

namespace {
/// The bantam preset with the first line matching `pattern` replaced by `replacement`
/// (or removed when the replacement is empty).
std::string edited_preset(const std::string& pattern, const std::string& replacement) {
  const std::string text(preset_text("bantam"));
  const std::regex re(pattern, std::regex::multiline);
  REQUIRE(std::regex_search(text, re));
  return std::regex_replace(text, re, replacement, std::regex_constants::format_first_only);
}

/// Parsing must fail with an InputError whose message names `key`.
void require_rejected(const std::string& text, const std::string& key) {
  try {
    parse_scenario(text, "edited.toml");
    FAIL("accepted input that should be rejected for " << key);
  } catch (const InputError& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.find("edited.toml") != std::string::npos);
    CHECK(msg.find(key) != std::string::npos);
    CHECK(msg.find('\n') == std::string::npos);
  }
}
}  // namespace

TEST_CASE("every embedded preset loads and is general in n and m", "[model][config]") {
  const auto presets = preset_list();
  REQUIRE(presets.size() >= 2);
  for (const PresetInfo& p : presets) {
    const Scenario s = load_preset(p.name);
    CHECK(s.name == p.name);
    CHECK(s.B.rows() == s.n());
    CHECK(s.theta_hat.theta1.size() == s.m());
  }
  // The two presets differ in exactly one entry of B (PAPER-NOTES §5.2).
  const Scenario a = load_preset("bantam"), b = load_preset("bantam-b33");
  const Eigen::MatrixXd diff = (a.B - b.B).cwiseAbs();
  CHECK((diff.array() > 0.0).count() == 1);
  CHECK(a.A == b.A);
}

TEST_CASE("show-config output parses back to the same scenario", "[model][config]") {
  const Scenario s = load_preset("bantam");
  const Scenario r = parse_scenario(scenario_to_toml(s), "roundtrip.toml");
  CHECK(r.A == s.A);
  CHECK(r.B == s.B);
  CHECK(r.B_hat == s.B_hat);
  CHECK(r.theta_hat.theta1 == s.theta_hat.theta1);
  CHECK(r.theta_true.theta2 == s.theta_true.theta2);
  CHECK(r.reference.A_m == s.reference.A_m);
  CHECK(r.gust.direction == s.gust.direction);
  CHECK(r.gains.k_s == s.gains.k_s);
  CHECK(r.gains.beta == s.gains.beta);
  CHECK(r.gains.gamma == s.gains.gamma);
  CHECK(r.controller.epsilon_sat == s.controller.epsilon_sat);
  CHECK(r.uncertainty.theta1_deviation == s.uncertainty.theta1_deviation);
  CHECK(r.x0 == s.x0);
  CHECK(r.simulation.step == s.simulation.step);
  CHECK(r.state_units == s.state_units);
  CHECK(r.montecarlo.seed == s.montecarlo.seed);
}

TEST_CASE("a small custom scenario with other n and m parses, with defaults filled in", "[model][config]") {
  const Scenario s = testing::small_2x4();
  CHECK(s.n() == 2);
  CHECK(s.m() == 4);
  CHECK(s.gains.k_s == Eigen::VectorXd::Constant(2, 1.5));  // one number broadcast to n
  CHECK_FALSE(s.gust.enabled);                             // no [gust] section
  CHECK(s.B_hat == s.B);                                   // B_hat defaults to B
  CHECK(s.theta_true.theta1 == s.theta_hat.theta1);        // true parameters default to θ̂
  CHECK(s.xm0 == Eigen::VectorXd::Zero(2));
  CHECK(s.uncertainty.theta1_deviation == Eigen::VectorXd::Constant(4, 0.3));
  CHECK(s.controller.mu1_sign == Mu1Sign::Convergent);
  CHECK_FALSE(s.controller.allocation.has_value());
}

TEST_CASE("bad input is rejected with the file and key named", "[model][config]") {
  SECTION("malformed TOML") {
    require_rejected(edited_preset("^gamma = .*$", "gamma = = 0.3"), "malformed TOML");
  }
  SECTION("missing key") { require_rejected(edited_preset("^gamma = .*$", ""), "gains.gamma"); }
  SECTION("wrong matrix size") {
    require_rejected(edited_preset("^B_m = .*$", "B_m = [1.0, 2.0]"), "reference.B_m");
  }
  SECTION("ragged matrix") {
    require_rejected(edited_preset("^A_m = \\[\\[.*$", "A_m = [[1.0, 0.0],"), "reference.A_m[0]");
  }
  SECTION("NaN") { require_rejected(edited_preset("^gamma = .*$", "gamma = nan"), "gains.gamma"); }
  SECTION("non-positive theta") {
    require_rejected(edited_preset("^theta1_hat = \\[[^,]*,", "theta1_hat = [-1.0,"), "sja.theta1_hat[0]");
  }
  SECTION("theta2_hat not above epsilon_sat") {
    require_rejected(edited_preset("^epsilon_sat = .*$", "epsilon_sat = 50.0"), "sja.theta2_hat[0]");
  }
  SECTION("negative gain") {
    require_rejected(edited_preset("^k_s = .*$", "k_s = [0.1, -0.15, 2.3]"), "gains.k_s[1]");
  }
  SECTION("wrong gain length") {
    require_rejected(edited_preset("^beta = .*$", "beta = [1.0, 2.0]"), "gains.beta");
  }
  SECTION("rank-deficient B") {
    require_rejected(edited_preset("^B = \\[\\[.*$", "B = [[0.0, 0.0, 0.0, 0.0, 0.0, 0.0],"), "plant.B_hat");
  }
  SECTION("wrong type") {
    require_rejected(edited_preset("^horizon = .*$", "horizon = \"long\""), "simulation.horizon");
  }
  SECTION("unknown integrator") {
    require_rejected(edited_preset("^integrator = .*$", "integrator = \"euler\""), "simulation.integrator");
  }
  SECTION("deviation of 100 %") {
    require_rejected(edited_preset("^theta1_deviation = .*$", "theta1_deviation = 1.0"),
                     "uncertainty.theta1_deviation[0]");
  }
}

TEST_CASE("unknown preset and unreadable file are input errors", "[model][config]") {
  CHECK_THROWS_AS(load_preset("no-such-preset"), InputError);
  try {
    load_scenario_file("/nonexistent/dir/x.toml");
    FAIL("opened a file that does not exist");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("/nonexistent/dir/x.toml") != std::string::npos);
  }
}
