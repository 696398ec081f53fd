// The peaks against the physical limits (sja.u_limit, sja.v_limit) over random scenarios, n = 1
// and m = n included: the share of each limit a run used equals the largest |u_i|/u_limit_i and
// v_i/v_limit_i of its time series recorded at every step (a second computation from the
// signals); the batched kernel gives the same bits; a run is within its limits exactly when every
// recorded sample is; and a study's check counts what the series show.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "analysis/simulation/batch_simulation.hpp"
#include "analysis/simulation/physical_limits.hpp"
#include "analysis/simulation/simulation.hpp"
#include "analysis/certificate/parameter_point.hpp"
#include "analysis/region/basin.hpp"
#include "claims/random_scenarios.hpp"

using namespace sjacert;
using sjacert::testing::kClaimShapes;
using sjacert::testing::random_claim_scenario;

namespace {

struct SeriesPeaks {
  Eigen::VectorXd u, v;  ///< per array: max over the samples before T of |u_j| and v_j
};

/// The per-array maxima of a series recorded at every step start (the final sample at T, which
/// no step starts from, excluded).
SeriesPeaks series_peaks(const TimeSeries& ts, double horizon, double h) {
  const Eigen::Index m = ts.u.cols();
  SeriesPeaks p{Eigen::VectorXd::Zero(m), Eigen::VectorXd::Zero(m)};
  for (Eigen::Index k = 0; k < ts.samples(); ++k) {
    if (ts.t(k) > horizon - 0.5 * h) continue;
    for (Eigen::Index j = 0; j < m; ++j) {
      p.u(j) = std::max(p.u(j), std::abs(ts.u(k, j)));
      p.v(j) = std::max(p.v(j), ts.v(k, j));
    }
  }
  return p;
}

SimulationOptions recorded(const SimulationSettings& settings) {
  SimulationOptions o;
  o.settings = settings;
  o.settings.record_interval = settings.step;
  o.recording = SeriesRecording::Record;
  return o;
}

}  // namespace

TEST_CASE("the share of a limit used is the recorded series' largest |u_i|/u_limit_i and v_i/v_limit_i",
          "[simulation][limits]") {
  std::mt19937_64 gen(2026);
  std::uniform_real_distribution<double> ratio(0.6, 1.4);
  int runs = 0, within = 0, exceeded = 0;
  for (int trial = 0; trial < 12; ++trial) {
    testing::ClaimScenarioOptions co;
    co.max_states = 3;
    Scenario s = random_claim_scenario(gen, kClaimShapes[trial % std::size(kClaimShapes)], co);
    SimulationSettings settings;
    settings.horizon = 2.0;
    settings.step = stable_rk4_step(s, nominal_point(s), 1e-3, 1.5).step;
    if (settings.horizon / settings.step > 50'000) continue;
    INFO("trial " << trial << ", n = " << s.n() << ", m = " << s.m());
    // A first run without limits gives each array's peaks; the limits are set around them, so
    // that some runs stay within and some exceed.
    SimulationResult free_run = simulate(s, s.theta_hat, recorded(settings));
    REQUIRE(free_run.summary.u_limit_use == 0.0);
    REQUIRE(free_run.summary.v_limit_use == 0.0);
    const SeriesPeaks free_peaks = series_peaks(free_run.series, settings.horizon, settings.step);
    s.u_limit.resize(s.m());
    s.v_limit.resize(s.m());
    for (int j = 0; j < s.m(); ++j) {
      s.u_limit(j) = std::max(free_peaks.u(j), 1e-3) * ratio(gen);
      s.v_limit(j) = free_peaks.v(j) * ratio(gen);
    }
    const SimulationResult r = simulate(s, s.theta_hat, recorded(settings));
    const SeriesPeaks p = series_peaks(r.series, settings.horizon, settings.step);
    const double u_use = (p.u.array() / s.u_limit.array()).maxCoeff();
    const double v_use = (p.v.array() / s.v_limit.array()).maxCoeff();
    CHECK(r.summary.u_limit_use == u_use);
    CHECK(r.summary.v_limit_use == v_use);
    CHECK(r.summary.peak_u == p.u.maxCoeff());
    const bool series_within = (p.u.array() <= s.u_limit.array()).all() && (p.v.array() <= s.v_limit.array()).all();
    CHECK(within_limits(s, r.summary) == series_within);
    (series_within ? within : exceeded)++;
    ++runs;

    // The batched kernel: the same bits (n <= 3).
    BatchSimulationOptions bo;
    bo.simulation = settings;
    const SjaParameters cases[] = {s.theta_hat};
    const BatchSimulationResult b = simulate_batch(s, cases, bo);
    REQUIRE(b.cases.size() == 1);
    CHECK(b.cases[0].summary.u_limit_use == r.summary.u_limit_use);
    CHECK(b.cases[0].summary.v_limit_use == r.summary.v_limit_use);
    CHECK(b.cases[0].summary.peak_u == r.summary.peak_u);
    CHECK(b.cases[0].summary.peak_v == r.summary.peak_v);

    // A check of this one run says what the series says.
    const SimulationSummary one[] = {r.summary};
    const LimitsCheck c = check_limits(s, one, {}, "runs");
    CHECK(c.status == (series_within ? LimitsStatus::Within : LimitsStatus::Exceeded));
    CHECK(c.exceeded == (series_within ? 0 : 1));
    CHECK(c.u_use == u_use);
    CHECK(c.v_use == v_use);
  }
  CHECK(runs >= 8);
  CHECK(within >= 1);
  CHECK(exceeded >= 1);
}

TEST_CASE("equal limits on every array: the share used is the peak over the limit", "[simulation][limits]") {
  std::mt19937_64 gen(7);
  for (int trial = 0; trial < 4; ++trial) {
    testing::ClaimScenarioOptions co;
    co.max_states = 2;
    Scenario s = random_claim_scenario(gen, kClaimShapes[trial % std::size(kClaimShapes)], co);
    SimulationOptions o;
    o.settings.horizon = 1.0;
    o.settings.step = stable_rk4_step(s, nominal_point(s), 1e-3, 1.5).step;
    if (o.settings.horizon / o.settings.step > 50'000) continue;
    s.u_limit = Eigen::VectorXd::Constant(s.m(), 3.0);
    s.v_limit = Eigen::VectorXd::Constant(s.m(), 7.0);
    const SimulationResult r = simulate(s, s.theta_hat, o);
    // Division by a positive number is monotone in rounding: max_t(|u|/L) = max_t(|u|)/L.
    CHECK(r.summary.u_limit_use == r.summary.peak_u / 3.0);
    CHECK(r.summary.v_limit_use == r.summary.peak_v / 7.0);
  }
}

TEST_CASE("a study's check counts the runs above a limit and names the worst", "[simulation][limits]") {
  Scenario s;
  s.u_limit = Eigen::VectorXd::Constant(2, 10.0);
  std::vector<SimulationSummary> runs(4);
  const double uses[] = {0.5, 1.25, 1.0, 2.0};
  for (std::size_t k = 0; k < runs.size(); ++k) {
    runs[k].u_limit_use = uses[k];
    runs[k].v_limit_use = 5.0;  // v_limit not set: ignored
  }
  const std::int64_t indices[] = {10, 11, 12, 13};
  const LimitsCheck c = check_limits(s, runs, indices, "cases");
  CHECK(c.status == LimitsStatus::Exceeded);
  CHECK(c.exceeded == 2);  // 1.0 is at the limit, within it
  CHECK(c.u_use == 2.0);
  CHECK(c.u_worst == 13);
  CHECK_FALSE(c.v_set);
  CHECK_THAT(c.message, Catch::Contains("EXCEEDED in 2 of 4 cases") && Catch::Contains("sja.v_limit not set"));

  Scenario none;
  const LimitsCheck n = check_limits(none, runs, indices, "cases");
  CHECK(n.status == LimitsStatus::NotSet);
  CHECK(n.exceeded == 0);
  CHECK_THAT(n.message, Catch::Contains("sja.u_limit") && Catch::Contains("not checked"));
  const SimulationSummary single[] = {runs[1]};
  CHECK_THAT(check_limits(s, single, {}, "runs").message, Catch::StartsWith("EXCEEDED: |u| up to 125 % of sja.u_limit"));
}
