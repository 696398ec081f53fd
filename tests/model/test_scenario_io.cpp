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
    parse_configuration(text, "edited.toml");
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
  // The two presets differ in exactly one entry of B (docs/paper-notes.md §5.2).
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
  CHECK(r.uncertainty.theta1.minus == s.uncertainty.theta1.minus);
  CHECK(r.uncertainty.theta1.plus == s.uncertainty.theta1.plus);
  CHECK(r.x0 == s.x0);
  CHECK(r.state_units == s.state_units);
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
  CHECK(s.uncertainty.theta1.minus == Eigen::VectorXd::Constant(4, 0.3));
  CHECK(s.uncertainty.theta1.is_symmetric());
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

TEST_CASE("sja.u_limit and sja.v_limit: a number for every array or one per array, positive, written back",
          "[model][config]") {
  // The preset sets no limit.
  CHECK(parse_configuration(std::string(preset_text("bantam")), "bantam.toml").scenario.u_limit.size() == 0);
  const Configuration one = parse_configuration(edited_preset("^theta2_hat = (.*)$", "theta2_hat = $1\nu_limit = 30.0"), "edited.toml");
  REQUIRE(one.scenario.u_limit.size() == one.scenario.m());
  CHECK((one.scenario.u_limit.array() == 30.0).all());
  CHECK(one.scenario.v_limit.size() == 0);
  const Configuration back = parse_configuration(configuration_to_toml(one), "back.toml");
  CHECK(back.scenario.u_limit == one.scenario.u_limit);
  CHECK(back.scenario.v_limit.size() == 0);
  const Configuration per = parse_configuration(
      edited_preset("^theta2_hat = (.*)$", "theta2_hat = $1\nv_limit = [100.0, 110.0, 120.0, 130.0, 140.0, 150.0]"), "edited.toml");
  REQUIRE(per.scenario.v_limit.size() == 6);
  CHECK(per.scenario.v_limit(5) == 150.0);
  require_rejected(edited_preset("^theta2_hat = (.*)$", "theta2_hat = $1\nu_limit = [30.0, 30.0]"), "sja.u_limit");
  require_rejected(edited_preset("^theta2_hat = (.*)$", "theta2_hat = $1\nv_limit = -1.0"), "sja.v_limit[0]");
  require_rejected(edited_preset("^theta2_hat = (.*)$", "theta2_hat = $1\nu_limit = nan"), "sja.u_limit");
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

TEST_CASE("a key or table outside the schema is rejected with its line and a suggestion", "[model][config]") {
  SECTION("mistyped key") {
    const std::string text = edited_preset("^horizon = (.*)$", "horizn = $1");
    try {
      parse_configuration(text, "edited.toml");
      FAIL("accepted a mistyped key");
    } catch (const InputError& e) {
      const std::string msg = e.what();
      INFO(msg);
      CHECK(std::regex_search(msg, std::regex("^edited\\.toml:[0-9]+: simulation\\.horizn: unknown key")));
      CHECK(msg.find("did you mean 'simulation.horizon'") != std::string::npos);
    }
  }
  SECTION("mistyped table") {
    const std::string text = std::string(preset_text("bantam")) + "\n[simulaton]\nstep = 1e-3\n";
    try {
      parse_configuration(text, "edited.toml");
      FAIL("accepted a mistyped table");
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find("unknown table (did you mean 'simulation'?)") != std::string::npos);
    }
  }
  SECTION("a key of a disabled section is still part of the schema") {
    const std::string text = edited_preset("^enabled = true$", "enabled = false");
    CHECK_NOTHROW(parse_configuration(text, "edited.toml"));
  }
  SECTION("a missing key names the near miss that was written") {
    const std::string text = edited_preset("^gamma = (.*)$", "gama = $1");
    try {
      parse_configuration(text, "edited.toml");
      FAIL("accepted a missing key");
    } catch (const InputError& e) {
      const std::string msg = e.what();
      INFO(msg);
      CHECK(msg.find("gains.gamma: missing key") != std::string::npos);
      CHECK(msg.find("gains.gama") != std::string::npos);
    }
  }
}

TEST_CASE("later configuration layers override single keys of earlier ones", "[model][config]") {
  const ConfigurationText base{std::string(preset_text("bantam")), "preset:bantam"};
  const ConfigurationText top{"[gains]\ngamma = 0.7\n[simulation]\nhorizon = 3.5\n", "top.toml"};
  const Configuration c = parse_configuration({base, top});
  const Configuration b = parse_configuration({base});
  CHECK(c.scenario.gains.gamma == 0.7);
  CHECK(c.scenario.gains.k_s == b.scenario.gains.k_s);  // the rest of [gains] is kept
  CHECK(c.run.simulation.horizon == 3.5);
  CHECK(c.run.simulation.step == b.run.simulation.step);
  CHECK(c.scenario.source == "preset:bantam + top.toml");
  // An error names the layer that set the offending value.
  const ConfigurationText bad{"[gains]\ngamma = -1.0\n", "bad.toml"};
  try {
    parse_configuration({base, bad});
    FAIL("accepted a negative gamma");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).rfind("bad.toml:2: gains.gamma", 0) == 0);
  }
}

TEST_CASE("asymmetric uncertainty bounds per array", "[model][config]") {
  const std::string text = edited_preset("^theta1_deviation = .*$",
                                         "theta1_deviation_minus = [0.1, 0.1, 0.2, 0.2, 0.3, 0.3]\n"
                                         "theta1_deviation_plus = 0.25\nsource = \"bench fit, 95 %\"");
  const Scenario s = parse_scenario(text, "edited.toml");
  CHECK(s.uncertainty.theta1.minus(4) == 0.3);
  CHECK(s.uncertainty.theta1.plus == Eigen::VectorXd::Constant(6, 0.25));
  CHECK_FALSE(s.uncertainty.theta1.is_symmetric());
  CHECK(s.uncertainty.theta1.max_deviation() == 0.3);
  CHECK(s.uncertainty.source == "bench fit, 95 %");
  // Both forms at once, or one side alone, are errors.
  require_rejected(edited_preset("^theta1_deviation = .*$", "theta1_deviation = 0.3\ntheta1_deviation_plus = 0.2"),
                   "uncertainty.theta1_deviation_plus");
  require_rejected(edited_preset("^theta1_deviation = .*$", "theta1_deviation_minus = 0.3"),
                   "uncertainty.theta1_deviation_plus");
  // The written form reads back to the same bounds.
  const Scenario r = parse_scenario(scenario_to_toml(s), "roundtrip.toml");
  CHECK(r.uncertainty.theta1.minus == s.uncertainty.theta1.minus);
  CHECK(r.uncertainty.theta1.plus == s.uncertainty.theta1.plus);
  CHECK(r.uncertainty.source == s.uncertainty.source);
}

TEST_CASE("show-config writes the shortest round-trip decimals and keeps the source comments", "[model][config]") {
  const Configuration c = load_preset_configuration("bantam");
  const std::string text = configuration_to_toml(c);
  // 0.1 is written as 0.1, not as its 17-digit expansion.
  CHECK(text.find("k_s = [0.1, 0.15, 2.3]") != std::string::npos);
  CHECK(text.find("0.10000000000000001") == std::string::npos);
  // Every ASSUMPTION marker and every equation reference of the preset survives.
  const std::string preset(preset_text("bantam"));
  auto count = [](const std::string& s, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
    return n;
  };
  CHECK(count(text, "ASSUMPTION") == count(preset, "ASSUMPTION"));
  CHECK(count(text, "eq. (") == count(preset, "eq. ("));
  // And it reads back to the same configuration, bit for bit.
  const Configuration r = parse_configuration(text, "roundtrip.toml");
  CHECK(r.scenario.A == c.scenario.A);
  CHECK(r.scenario.gains.k_s == c.scenario.gains.k_s);
  CHECK(r.run.simulation.step == c.run.simulation.step);
  CHECK(r.run.simulation.max_steps == c.run.simulation.max_steps);
  CHECK(r.run.montecarlo.seed == c.run.montecarlo.seed);
  CHECK(r.run.montecarlo.criterion.tolerance == c.run.montecarlo.criterion.tolerance);
  // Writing again gives the same text (apart from the line that names the source).
  auto without_source_line = [](const std::string& t) {
    return std::regex_replace(t, std::regex("# Fully resolved configuration[^\n]*\n"), "");
  };
  CHECK(without_source_line(configuration_to_toml(r)) == without_source_line(text));
}

TEST_CASE("run settings are validated against each other", "[model][config]") {
  SECTION("a step that would need more steps than the budget") {
    require_rejected(edited_preset("^step = .*$", "step = 1e-300"), "simulation.step");
  }
  SECTION("a record interval finer than the budget allows") {
    require_rejected(edited_preset("^record_interval = .*$", "record_interval = 1e-300"), "simulation.record_interval");
  }
  SECTION("an integer key out of range") {
    require_rejected(edited_preset("^cases = .*$", "cases = -3"), "montecarlo.cases");
    require_rejected(edited_preset("^seed = .*$", "seed = -1"), "montecarlo.seed");
  }
}

TEST_CASE("the [optimize] section reads, writes back and is validated key by key", "[model][config]") {
  const std::string base(preset_text("bantam"));
  const std::string section = R"(
[optimize]
k_s_bounds = [0.05, 50.0]
scale = "linear"
quantile = 1.0
weight_peak_u = 0.0
v_max = 40.0
ks_condition = "w"
beta_condition = "without_gust"
certificate_points = "corners"
min_p_star = 0.02
train_cases = 8
validate_seed = 9
validate_deviation = 0.5
bound_factor = 30.0
keep_certificate = false
)";
  const Configuration c = parse_configuration(base + section, "opt.toml");
  const OptimizeSettings& o = c.run.optimize;
  const OptimizeSettings defaults;
  REQUIRE(o.k_s);
  CHECK(o.k_s->min == 0.05);
  CHECK(o.k_s->max == 50.0);
  CHECK_FALSE(o.beta.has_value());  // absent bounds: relative to the start gains
  CHECK(o.bound_factor == 30.0);
  CHECK_FALSE(o.keep_certificate);
  CHECK(o.scale == GainScale::Linear);
  CHECK(o.quantile == 1.0);
  CHECK(o.weight_peak_u == 0.0);
  CHECK(o.v_max == 40.0);
  CHECK(o.ks_condition == KsConstraint::W);
  CHECK(o.beta_condition == BetaConstraint::WithoutGust);
  CHECK(o.certificate_points == CertificatePoints::Corners);
  CHECK(o.min_p_star == 0.02);
  CHECK_FALSE(o.train_deviation.has_value());
  CHECK(o.validate_deviation == 0.5);
  CHECK(o.train_cases == 8);
  CHECK(o.validate_seed == 9);

  // Without the section every default holds; with it, the written text reads back identically.
  const OptimizeSettings& p = parse_configuration(base, "plain.toml").run.optimize;
  CHECK_FALSE(p.k_s.has_value());
  CHECK(p.bound_factor == defaults.bound_factor);  // absent keys keep the defaults of the struct
  CHECK(p.keep_certificate == defaults.keep_certificate);
  CHECK_FALSE(p.v_max.has_value());
  const Configuration r = parse_configuration(configuration_to_toml(c), "roundtrip.toml");
  REQUIRE(r.run.optimize.k_s);
  CHECK(r.run.optimize.k_s->max == o.k_s->max);
  CHECK_FALSE(r.run.optimize.beta.has_value());  // relative bounds stay relative in the written text
  CHECK(r.run.optimize.bound_factor == 30.0);
  CHECK_FALSE(r.run.optimize.keep_certificate);
  CHECK(r.run.optimize.v_max == o.v_max);
  CHECK(r.run.optimize.min_p_star == o.min_p_star);
  CHECK(r.run.optimize.validate_deviation == o.validate_deviation);
  CHECK_FALSE(r.run.optimize.train_deviation.has_value());
  CHECK(r.run.optimize.certificate_points == o.certificate_points);
  CHECK(configuration_to_toml(r).find("[optimize]") != std::string::npos);

  // Each bad value names its key.
  require_rejected(base + "\n[optimize]\nk_s_bounds = [2.0, 1.0]\n", "optimize.k_s_bounds");
  require_rejected(base + "\n[optimize]\nbeta_bounds = [0.0, 1.0]\n", "optimize.beta_bounds");  // log scale
  require_rejected(base + "\n[optimize]\nquantile = 0.0\n", "optimize.quantile");
  require_rejected(base + "\n[optimize]\nbound_factor = 0.5\n", "optimize.bound_factor");
  require_rejected(base + "\n[optimize]\nkeep_certificate = 1\n", "optimize.keep_certificate");
  require_rejected(base + "\n[optimize]\nweight_clipped = -1.0\n", "optimize.weight_clipped");
  require_rejected(base + "\n[optimize]\nvalidate_seed = 1\n", "optimize.validate_seed");
  require_rejected(base + "\n[optimize]\ntrain_deviation = 1.0\n", "optimize.train_deviation");
  require_rejected(base + "\n[optimize]\nks_condition = \"yes\"\n", "optimize.ks_condition");
  require_rejected(base + "\n[optimize]\nk_s_bound = [1.0, 2.0]\n", "optimize.k_s_bounds");  // did you mean
}

TEST_CASE("controller.state_order is read strictly, written back, and absent by default", "[model][config]") {
  auto with_order = [](const std::string& value) {
    return edited_preset("^mu1_sign = .*$", "$&\nstate_order = " + value);
  };
  auto without_source_line = [](const std::string& t) {
    return std::regex_replace(t, std::regex("# Fully resolved configuration[^\n]*\n"), "");
  };
  const Configuration plain = load_preset_configuration("bantam");
  CHECK_FALSE(plain.scenario.controller.state_order);
  CHECK(configuration_to_toml(plain).find("state_order") == std::string::npos);  // the default is not written

  const Configuration c = parse_configuration(with_order("[2, 0, 1]"), "ordered.toml");
  REQUIRE(c.scenario.controller.state_order);
  CHECK(*c.scenario.controller.state_order == std::vector<int>{2, 0, 1});
  const std::string text = configuration_to_toml(c);
  CHECK(text.find("\nstate_order = [2, 0, 1]\n") != std::string::npos);
  const Configuration r = parse_configuration(text, "roundtrip.toml");
  CHECK(r.scenario.controller.state_order == c.scenario.controller.state_order);
  CHECK(without_source_line(configuration_to_toml(r)) == without_source_line(text));
  // A later layer overrides it like any key.
  const Configuration layered = parse_configuration(
      {{with_order("[2, 0, 1]"), "a.toml"}, {"[controller]\nstate_order = [0, 2, 1]\n", "b.toml"}});
  CHECK(*layered.scenario.controller.state_order == std::vector<int>{0, 2, 1});

  SECTION("not a permutation of the states") {
    require_rejected(with_order("[0, 0, 1]"), "controller.state_order[1] = 0");
    require_rejected(with_order("[1, 0]"), "controller.state_order: expected 3 entries, got 2");
    require_rejected(with_order("[0, 1, 2, 3]"), "controller.state_order: expected 3 entries, got 4");
    require_rejected(with_order("[0, 1, 3]"), "controller.state_order[2]: 3 must lie in [0, 2]");
    require_rejected(with_order("[0, -1, 2]"), "controller.state_order[1]: -1 must lie in [0, 2]");
  }
  SECTION("not integers") {
    require_rejected(with_order("[0, 1.0, 2]"), "controller.state_order[1]: expected an integer");
    require_rejected(with_order("1"), "controller.state_order: expected a non-empty array of integers");
    require_rejected(with_order("[]"), "controller.state_order: expected a non-empty array of integers");
  }
  SECTION("a scenario built in code is validated too") {
    Scenario s = c.scenario;
    s.controller.state_order = std::vector<int>{2, 2, 1};
    CHECK_THROWS_AS(validate_scenario(s), InputError);
    s.controller.state_order = std::vector<int>{2, 0, 5};
    CHECK_THROWS_AS(validate_scenario(s), InputError);
  }
}

namespace {
/// The message of the InputError that parsing the bantam preset with `layer` on top throws.
std::string layered_error(const std::string& layer) {
  try {
    parse_configuration({preset_layer("bantam"), {layer, "layer.toml"}});
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST_CASE("an integer beyond 64 bits names the file, line and key", "[model][config]") {
  // toml++ fails to parse such an integer; the reader finds the key from the text itself.
  const std::string range = "is outside the range of a TOML integer [-9223372036854775808, 9223372036854775807]";
  CHECK(layered_error("[montecarlo]\ncases = 2\nseed = 18446744073709551616\n") ==
        "layer.toml:3: montecarlo.seed: 18446744073709551616 " + range);
  CHECK(layered_error("montecarlo.seed = 99999999999999999999 # a comment\n") ==
        "layer.toml:1: montecarlo.seed: 99999999999999999999 " + range);
  CHECK(layered_error("[reference]\ninput = { kind = \"step\", amplitude = 99999999999999999999 }\n") ==
        "layer.toml:2: reference.input.amplitude: 99999999999999999999 " + range);
  // A multi-line array: the value belongs to the key of the line that opened it.
  CHECK(layered_error("[gains]\nk_s = [1.0,\n  2.0,\n  99999999999999999999]\n") ==
        "layer.toml:4: gains.k_s: 99999999999999999999 " + range);
  // The largest integer TOML holds is read (and seeds accept it).
  const Configuration c = parse_configuration({preset_layer("bantam"), {"[montecarlo]\nseed = 9223372036854775807\n", "l"}});
  CHECK(c.run.montecarlo.seed == 9223372036854775807ULL);
}

TEST_CASE("keys that reference.input.kind = \"zero\" does not use are warnings, and not written", "[model][config]") {
  const Configuration warned =
      parse_configuration({preset_layer("bantam"), {"[reference]\ninput = { kind = \"zero\", phase = 0.5 }\n", "z.toml"}});
  REQUIRE(warned.warnings.size() == 1);
  CHECK(warned.warnings[0] ==
        "z.toml:2: reference.input.phase = 0.5: not used with reference.input.kind = \"zero\" (the reference input is 0)");
  // The preset's sine amplitude is under the file's kind = "zero": not the file's doing.
  const Configuration quiet =
      parse_configuration({preset_layer("bantam"), {"[reference]\ninput = { kind = \"zero\" }\n", "z.toml"}});
  CHECK(quiet.warnings.empty());
  // Written back, the kind stands alone, and reading that gives no warning.
  const std::string text = configuration_to_toml(quiet);
  CHECK(text.find("input = { kind = \"zero\" }") != std::string::npos);
  CHECK(parse_configuration(text, "written.toml").warnings.empty());
  CHECK(load_preset_configuration("bantam").warnings.empty());
}
