// The worst case found by search (sjacert falsify) on bantam: for every measure it is at least
// as bad as the worst of a Monte Carlo study of as many simulations (the search also moves the
// gust), and worse unless the study's worst sits at the guard's bound on v; its value is the measure of its own replay,
// simulated again from the TOML layer it writes (a second path: the configuration reader and
// simulate()); it stays inside the searched ranges and within its budget.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "analysis/optimization/falsification.hpp"
#include "analysis/simulation/monte_carlo.hpp"
#include "model/enum_names.hpp"
#include "model/input_error.hpp"
#include "model/scenario_io.hpp"
#include "reports/falsification_report.hpp"

using namespace sjacert;

namespace {

/// The measure of a Monte Carlo case, read from its summary (not through run_measure).
double summary_measure(FalsifyMeasure m, const MonteCarloCase& c) {
  const SimulationSummary& y = c.simulation.summary;
  const bool done = c.simulation.status == SimulationStatus::Completed;
  switch (m) {
    case FalsifyMeasure::TailError: return done ? y.tail_max_error : INFINITY;
    case FalsifyMeasure::TrackingIntegral: return done ? y.rms_error * y.rms_error * y.end_time : INFINITY;
    case FalsifyMeasure::PeakU: return y.peak_u;
    case FalsifyMeasure::PeakV: return y.peak_v;
    case FalsifyMeasure::ClippedTime: return y.clipped_time;
  }
  return NAN;
}

}  // namespace

TEST_CASE("falsify finds a case at least as bad as the Monte Carlo worst at an equal number of simulations",
          "[optimization][falsify]") {
  const Configuration c = load_preset_configuration("bantam");
  const Scenario& s = c.scenario;
  constexpr int kSimulations = 40;
  FalsifyOptions fo = falsify_options(c.run);
  fo.simulation.horizon = 6.0;
  fo.budget = kSimulations;
  MonteCarloOptions mo = monte_carlo_options(c.run);
  mo.simulation = fo.simulation;
  mo.settings.cases = kSimulations;
  const MonteCarloResult mc = run_monte_carlo(s, mo);

  for (const auto& [measure, name] : kFalsifyMeasureNames) {
    INFO("measure " << name);
    fo.measure = measure;
    const FalsifyResult r = falsify(s, fo, c.run.montecarlo.criterion);
    CHECK(r.simulations <= kSimulations);
    CHECK(r.history.size() == static_cast<std::size_t>(r.simulations));
    CHECK(std::is_sorted(r.history.begin(), r.history.end()));
    double mc_worst = 0.0;
    for (const MonteCarloCase& k : mc.cases) mc_worst = std::max(mc_worst, summary_measure(measure, k));
    INFO("search " << r.value << ", Monte Carlo worst " << mc_worst << ", configured " << r.nominal_value);
    CHECK(r.value >= mc_worst);
    // The gust's amplitude drives the peaks and the error: the search finds strictly worse,
    // except where the Monte Carlo worst already sits at a bound no run can pass: v is at most
    // max_j θ̂1_j/ε_sat, where the guard (6) holds θ̂2 − u_d at ε_sat.
    const double v_bound = s.theta_hat.theta1.maxCoeff() / s.controller.epsilon_sat;
    if (measure == FalsifyMeasure::PeakV) CHECK(r.value <= v_bound);
    if (measure == FalsifyMeasure::PeakV && mc_worst == v_bound) CHECK(r.value == v_bound);
    else CHECK(r.value > mc_worst);
    CHECK(r.value >= r.nominal_value);
    for (const FalsifyVariable& v : r.variables) {
      INFO(v.name);
      CHECK(v.value >= v.lower);
      CHECK(v.value <= v.upper);
    }
    // The replay: the searched configuration with the layer on top, read and simulated again.
    const std::string base = configuration_to_toml(c);
    const Configuration replay = parse_configuration(
        std::vector<ConfigurationText>{{base, "bantam.toml"}, {falsify_worst_layer(s, r), "falsify_worst.toml"}});
    SimulationOptions so;
    so.settings = fo.simulation;
    so.tail_fraction = fo.tail_fraction;
    const SimulationResult again = simulate(replay.scenario, replay.scenario.theta_true, so);
    CHECK(run_measure(measure, again) == r.value);
  }
  CHECK_THAT(falsify(s, fo, c.run.montecarlo.criterion).guarantee, Catch::Contains("optimized") && Catch::Contains("nothing is proven"));
}

TEST_CASE("falsify on a one-state scenario without a gust searches theta alone", "[optimization][falsify]") {
  Configuration c = load_preset_configuration("bantam");
  Scenario& s = c.scenario;
  s.A = Eigen::MatrixXd::Constant(1, 1, -2.0);
  s.B = Eigen::MatrixXd::Constant(1, 1, 1.0);
  s.B_hat = s.B;
  s.theta_hat.theta1 = Eigen::VectorXd::Constant(1, 30.0);
  s.theta_hat.theta2 = Eigen::VectorXd::Constant(1, 15.0);
  s.theta_true = s.theta_hat;
  s.reference.A_m = Eigen::MatrixXd::Constant(1, 1, -3.0);
  s.reference.B_m = Eigen::VectorXd::Constant(1, 1.0);
  s.gust.enabled = false;
  s.gust.direction = Eigen::VectorXd::Zero(1);
  s.gains.k_s = Eigen::VectorXd::Constant(1, 5.0);
  s.gains.beta = Eigen::VectorXd::Constant(1, 1.0);
  s.uncertainty.theta1 = RelativeBounds::symmetric(Eigen::VectorXd::Constant(1, 0.2));
  s.uncertainty.theta2 = RelativeBounds::symmetric(Eigen::VectorXd::Constant(1, 0.2));
  s.x0 = Eigen::VectorXd::Constant(1, 0.1);
  s.xm0 = Eigen::VectorXd::Zero(1);
  s.controller.allocation.reset();
  s.controller.state_order.reset();
  FalsifyOptions fo = falsify_options(c.run);
  fo.simulation.horizon = 3.0;
  fo.budget = 12;
  fo.initial_error = 0.05;
  const FalsifyResult r = falsify(s, fo, c.run.montecarlo.criterion);
  REQUIRE(r.variables.size() == 3);  // θ1, θ2 ratios and x0
  CHECK_FALSE(r.gust_searched);
  CHECK(r.initial_searched);
  CHECK(r.simulations <= 12);
  CHECK(std::abs(r.worst.x0(0) - 0.1) <= 0.05);

  fo.budget = 2;  // the configured scenario, one global point and one polish point are the least
  CHECK_THROWS_WITH(falsify(s, fo, c.run.montecarlo.criterion), Catch::Contains("budget"));
  fo.budget = 3;
  CHECK(falsify(s, fo, c.run.montecarlo.criterion).simulations <= 3);
  fo.budget = 12;
  fo.reference_factor = 1.0;
  CHECK_THROWS_WITH(falsify(s, fo, c.run.montecarlo.criterion), Catch::Contains("reference_factor"));
}
