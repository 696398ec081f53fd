// The simulated basin (analysis/region/basin.hpp) and the sweep over k_s (analysis/region/region_sweep.hpp):
// the bisected radius brackets the boundary, a step-induced divergence is not taken for one,
// results do not depend on the thread count, and the sweep reports what the derivation gives.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <string>

#include <fmt/format.h>

#include "analysis/region/basin.hpp"
#include "analysis/region/guard_clip.hpp"
#include "analysis/region/region_sweep.hpp"
#include "model/scenario_io.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

namespace {

/// ẋ = x + u (unstable), zero reference, no gust.  The guard caps u at θ2 − λ ε_sat = 4 while u
/// is unbounded below, so an error e(0) < −4 cannot be recovered: the basin along −1 is finite
/// (along +1 it is too, but only through the overshoot of the linear loop below −4).
Configuration guard_limited_scalar() {
  // testing::unstable_scalar() (10 s horizon, divergence bound 1e4) with gains that stabilize
  // the plant while the guard is inactive.
  Configuration c = testing::unstable_scalar();
  Scenario& s = c.scenario;
  s.name = "guard_limited";
  s.A(0, 0) = 1.0;
  s.B(0, 0) = s.B_hat(0, 0) = 1.0;
  s.reference.input.kind = ReferenceInput::Kind::Zero;
  s.gains.k_s(0) = 2.0;
  s.gains.beta(0) = 0.1;
  s.gains.gamma = 1.0;
  s.controller.epsilon_sat = 1.0;
  s.x0(0) = 0.0;
  c.run.region.directions = 2;
  c.run.region.relative_tolerance = 0.01;
  c.run.region.initial_radius = 0.5;
  c.run.region.max_radius = 50.0;
  return c;
}

/// A stable scalar loop with a sine reference (A = A_m).
Configuration stable_scalar(double k_s, double theta2_hat = 3.0) {
  return parse_configuration(fmt::format(R"(
[scenario]
name = "stable"
[plant]
A = [[-1.0]]
B = [[1.0]]
[sja]
theta1_hat = [10.0]
theta2_hat = [{}]
[reference]
A_m = [[-1.0]]
B_m = [1.0]
input = {{ kind = "sine", amplitude = 0.5, frequency = 1.0 }}
[gains]
k_s = [{}]
beta = [1.125]
gamma = 2.0
[uncertainty]
theta1_deviation = 0.2
theta2_deviation = 0.1
[simulation]
horizon = 10.0
)",
                                         theta2_hat, k_s),
                             "stable.toml");
}

}  // namespace

TEST_CASE("the bisected basin radius brackets the boundary along a direction with a finite basin",
          "[analysis][basin]") {
  const Configuration c = guard_limited_scalar();
  BasinOptions o = basin_options(c.run);
  o.threads = 1;
  const BasinResult r = simulated_basin(c.scenario, c.scenario.theta_hat, o);
  REQUIRE(r.directions.size() == 2);
  const BasinDirection& minus = r.directions[1];
  REQUIRE(minus.direction(0) == -1.0);
  REQUIRE(minus.status == BasinDirectionStatus::Bracketed);
  CHECK(minus.failing - minus.radius <= o.relative_tolerance * minus.failing);
  CHECK(minus.radius < 4.0);  // no recovery below −4 (the capped u)
  CHECK(minus.confirmed);     // the failing end also fails with half the step
  auto converges = [&](double s) {
    return simulate_initial_error(c.scenario, c.scenario.theta_hat, s * minus.direction, o, minus.step).converged;
  };
  CHECK(converges(0.98 * minus.radius));
  CHECK_FALSE(converges(1.05 * minus.radius));
  CHECK(r.min_radius == std::min(r.directions[0].radius, minus.radius));
}

TEST_CASE("basin results do not depend on the thread count", "[analysis][basin]") {
  const Configuration c = stable_scalar(3.0);
  BasinOptions o = basin_options(c.run);
  o.directions = 2;
  o.max_radius = 8.0;
  o.threads = 1;
  const BasinResult a = simulated_basin(c.scenario, c.scenario.theta_hat, o);
  o.threads = 2;
  const BasinResult b = simulated_basin(c.scenario, c.scenario.theta_hat, o);
  REQUIRE(a.directions.size() == b.directions.size());
  for (std::size_t k = 0; k < a.directions.size(); ++k) {
    CHECK(a.directions[k].radius == b.directions[k].radius);
    CHECK(a.directions[k].failing == b.directions[k].failing);
    CHECK(a.directions[k].simulations == b.directions[k].simulations);
  }
}

TEST_CASE("basin directions: the +-axes first, then seeded random unit vectors", "[analysis][basin]") {
  const Eigen::MatrixXd D = basin_directions(3, 10, 5), E = basin_directions(3, 10, 5);
  CHECK(D == E);
  for (int k = 0; k < 6; ++k) {
    CHECK(D(k / 2, k) == (k % 2 == 0 ? 1.0 : -1.0));
    CHECK(D.col(k).cwiseAbs().sum() == 1.0);
  }
  for (int k = 0; k < 10; ++k) CHECK(D.col(k).norm() == Approx(1.0).epsilon(1e-14));
  CHECK((D.col(6) - D.col(7)).norm() > 1e-3);
  CHECK(basin_directions(3, 10, 6).col(8) != D.col(8));
}

TEST_CASE("the chosen RK4 step is stable for the loop's fastest mode, and a step-induced divergence is detected",
          "[analysis][basin]") {
  // k_s = 5000: the fast mode is about −(k_s + 1 − a), far outside RK4's interval at 1 ms.  The
  // guard is far away (θ̂2 = 1e4), so that it does not mask the numerical instability.
  const Configuration c = stable_scalar(5000.0, 1e4);
  const Scenario& s = c.scenario;
  const StableStep st = stable_rk4_step(s, s.theta_hat, 1e-3, 1.2);
  REQUIRE(st.halvings > 0);
  // Independent check on the scalar loop: ë = (a − (k+1))ė − γ(k+1)e, plus x_m, ∫e, μ1 modes.
  const double k = 5000.0, a = -1.0, gamma = 2.0;
  const double p = k + 1.0 - a, q = gamma * (k + 1.0);
  const double fast = 0.5 * (-p - std::sqrt(p * p - 4.0 * q));
  CHECK(st.spectral_radius == Approx(std::abs(fast)).epsilon(1e-6));
  auto amplification = [](double z) { return std::abs(1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0); };
  CHECK(amplification(1.2 * st.step * fast) <= 1.0);
  CHECK(amplification(1.2 * 2.0 * st.step * fast) > 1.0);
  // With the configured step the simulation fails; with the chosen one it converges.
  BasinOptions o = basin_options(c.run);
  o.max_run_steps = 10'000'000;
  o.max_radius = 2.0;
  const Eigen::VectorXd e0 = Eigen::VectorXd::Constant(1, 0.1);
  CHECK_FALSE(simulate_initial_error(s, s.theta_hat, e0, o, 1e-3).converged);
  CHECK(simulate_initial_error(s, s.theta_hat, e0, o, st.step).converged);
  // A search started with the unstable step is not fooled: the half-step confirmation finds
  // that the failure was the step's, halves it and reaches the verdict of the stable step.
  const Eigen::VectorXd d = Eigen::VectorXd::Constant(1, 1.0);
  const BasinDirection naive = search_direction(s, s.theta_hat, d, o, 1e-3);
  const BasinDirection chosen = search_direction(s, s.theta_hat, d, o, st.step);
  CHECK(naive.step_halvings >= 1);
  CHECK(naive.status == chosen.status);
  CHECK(chosen.status == BasinDirectionStatus::BeyondLimit);
  CHECK(naive.radius == chosen.radius);
}

TEST_CASE("the sweep reports what the derivation gives: none below the threshold, then one radius",
          "[analysis][region]") {
  Configuration c = stable_scalar(0.1);
  RegionSweepOptions o = region_sweep_options(c.run);
  o.scale_min = 0.1;
  o.scale_max = 100.0;
  o.scale_steps = 4;
  o.settings.directions = 2;
  o.settings.box_samples = 8;
  o.settings.max_radius = 4.0;
  o.threads = 2;
  const RegionSweepResult r = sweep_region(c.scenario, o);
  REQUIRE(r.points.size() == 4);
  REQUIRE(r.threshold_W.available);
  // k_s = c·0.1: W ≻ 0 for c·0.1 above a threshold (closed form for λ = 1: 2k > 1/4).
  CHECK(r.threshold_W.lower == Approx(0.125 / 0.1).epsilon(1e-8));
  double certified_radius = std::nan("");
  for (const RegionScalePoint& sp : r.points) {
    INFO("c = " << sp.scale);
    const bool passes = sp.scale > r.threshold_W.lower;
    CHECK((sp.point_W.status == RegionStatus::Certified) == passes);
    if (!passes) {
      CHECK(sp.point_W.status == RegionStatus::KsFails);
      continue;
    }
    if (std::isnan(certified_radius)) certified_radius = sp.point_W.radius;
    CHECK(sp.point_W.radius == certified_radius);  // ρ_f = 0: independent of k_s
    CHECK(sp.point_W.binding == RegionLimit::Guard);
    REQUIRE(sp.basin);
    // The simulated basin contains the certified ball (sampled along the axes).
    if (sp.basin->status == BasinStatus::Found) CHECK(sp.basin->min_radius >= sp.point_W.radius);
  }
  CHECK(r.status == RegionSweepStatus::Certified);
  REQUIRE(r.first_certified_scale_W);
  CHECK(*r.first_certified_scale_W == r.points[2].scale);  // c = 10: the first grid scale above 1.25
  REQUIRE(r.best_scale);
  // Identical with one thread.
  o.threads = 1;
  const RegionSweepResult one = sweep_region(c.scenario, o);
  for (std::size_t k = 0; k < r.points.size(); ++k) {
    REQUIRE(one.points[k].basin);
    CHECK(one.points[k].basin->min_radius == r.points[k].basin->min_radius);
    CHECK(one.points[k].box_W.worst_index == r.points[k].box_W.worst_index);
  }
}

namespace {

/// Every field of two direction results, exactly.
void check_same_search(const BasinDirection& a, const BasinDirection& b) {
  CHECK(a.direction == b.direction);
  CHECK(a.status == b.status);
  CHECK(a.radius == b.radius);
  CHECK(a.failing == b.failing);
  CHECK(a.simulations == b.simulations);
  CHECK(a.step == b.step);
  CHECK(a.step_halvings == b.step_halvings);
  CHECK(a.confirmed == b.confirmed);
}

}  // namespace

TEST_CASE("batched direction searches find what the scalar searches find", "[analysis][basin][batch]") {
  // The bantam loop (n = 3: the batched kernel reproduces simulate() to the bit) without the
  // gust (whose transient alone fails the tail criterion of short runs), 6 s runs, the 6 axes
  // and 4 random directions.
  Configuration c = load_preset_configuration("bantam");
  c.scenario.gust.enabled = false;
  c.run.simulation.horizon = 6.0;
  BasinOptions o = basin_options(c.run);
  o.directions = 10;
  o.max_radius = 64.0;
  o.relative_tolerance = 0.05;
  o.batched = false;
  const BasinResult scalar = simulated_basin(c.scenario, c.scenario.theta_hat, o);
  o.batched = true;
  const BasinResult batched = simulated_basin(c.scenario, c.scenario.theta_hat, o);
  REQUIRE(scalar.directions.size() == 10);
  REQUIRE(batched.directions.size() == 10);
  int bracketed = 0;
  for (std::size_t k = 0; k < 10; ++k) {
    INFO("direction " << k);
    check_same_search(batched.directions[k], scalar.directions[k]);
    bracketed += scalar.directions[k].status == BasinDirectionStatus::Bracketed ? 1 : 0;
  }
  CHECK(bracketed > 0);  // the comparison covers the bisection, not only the search limit
  CHECK(batched.min_radius == scalar.min_radius);
  CHECK(batched.simulations == scalar.simulations);
}

TEST_CASE("batched searches of several scenarios and steps in one call: the scalar results, in task order",
          "[analysis][basin][batch]") {
  // Two loops in one call: the stiff one started with an unstable step (its searches halve
  // the step, so batches of two steps coexist) and a benign one; parameters differ per task.
  const Configuration stiff = stable_scalar(5000.0, 1e4);
  const Configuration benign = stable_scalar(3.0);
  BasinOptions o = basin_options(benign.run);
  o.max_run_steps = 10'000'000;
  o.max_radius = 8.0;
  o.relative_tolerance = 0.02;
  SjaParameters weak = benign.scenario.theta_hat;
  weak.theta1 *= 0.8;
  const Eigen::VectorXd plus = Eigen::VectorXd::Constant(1, 1.0), minus = Eigen::VectorXd::Constant(1, -1.0);
  const std::vector<DirectionTask> tasks = {
      {&stiff.scenario, &stiff.scenario.theta_hat, plus, 1e-3, std::nullopt},
      {&benign.scenario, &benign.scenario.theta_hat, minus, 1e-3, std::nullopt},
      {&stiff.scenario, &stiff.scenario.theta_hat, minus, 1e-3, std::nullopt},
      {&benign.scenario, &weak, plus, 1e-3, std::nullopt},
      {&benign.scenario, &weak, minus, 5e-4, std::nullopt},
  };
  const std::vector<BasinDirection> found = search_directions(tasks, o);
  REQUIRE(found.size() == tasks.size());
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    INFO("task " << k);
    const DirectionTask& t = tasks[k];
    check_same_search(found[k], search_direction(*t.scenario, *t.theta, t.direction, o, t.step));
  }
  CHECK(found[0].step_halvings >= 1);  // the confirmation path ran in the batch
  // The scalar driver (batched off) gives the same.
  o.batched = false;
  const std::vector<BasinDirection> one_by_one = search_directions(tasks, o);
  for (std::size_t k = 0; k < tasks.size(); ++k) check_same_search(one_by_one[k], found[k]);
}

namespace {

/// The high-gain study: bantam without the gust, β = 2·β_required, k_s scaled by c ∈ [1e3, 1e6].
RegionSweepOptions high_gain_sweep() {
  RegionSweepOptions o;
  o.scale_min = 1e3;
  o.scale_max = 1e6;
  o.scale_steps = 3;
  o.beta_margin = 2.0;
  o.settings.directions = 2;
  o.settings.box_samples = 4;
  o.threads = 2;
  return o;
}

Scenario bantam_without_gust() {
  Scenario s = testing::bantam();
  s.gust.enabled = false;
  return s;
}

}  // namespace

TEST_CASE("the high-gain sweep on bantam has a basin at every scale", "[analysis][region][exponential]") {
  const Scenario s = bantam_without_gust();
  const RegionSweepOptions o = high_gain_sweep();
  const RegionSweepResult r = sweep_region(s, o);
  REQUIRE(r.points.size() == 3);
  for (const RegionScalePoint& sp : r.points) {
    INFO("c = " << sp.scale);
    REQUIRE(sp.basin);
    REQUIRE(sp.basin_worst);
    CHECK(sp.basin->status != BasinStatus::NotSimulated);
    CHECK(sp.basin_worst->status != BasinStatus::NotSimulated);
    CHECK(sp.reference);
    // Where RK4's stable step fits the run budget it is kept; beyond, the exponential integrator.
    Scenario scaled = s;
    scaled.gains.k_s = sp.k_s;
    scaled.gains.beta = r.beta;
    const StableStep rk4 = stable_rk4_step(scaled, r.theta, o.simulation.step, r.basin_options.stability_safety);
    const bool rk4_affordable = run_steps(o.simulation, rk4.step) <= o.settings.max_run_steps;
    CHECK((sp.basin->step.method == Integrator::Rk4) == rk4_affordable);
    // The certified ball lies inside the basin, and the guard never clips inside it (the
    // theorem, checked by simulation along the directions).
    REQUIRE(sp.guard_clip);
    for (const CertifiedSet* c : {&sp.point_paper, &sp.point_W}) {
      if (c->status != RegionStatus::Certified) continue;
      if (sp.basin->status == BasinStatus::Found) CHECK(sp.basin->min_radius >= c->radius);
      CHECK(sp.guard_clip->min_radius >= c->radius);
    }
    if (sp.conservatism_W) CHECK(*sp.conservatism_W == sp.basin->min_radius / sp.point_W.radius);
    // The clip bracket: a run from its lower end does not clip, one from its upper end does.
    const GuardClipDirection& g = sp.guard_clip->directions[0];
    if (std::isfinite(g.radius) && g.below > 0.0) {
      const Eigen::VectorXd d = basin_directions(3, 1, o.settings.seed).col(0);
      auto clipped = [&](double e) {
        return simulate_initial_error(scaled, r.theta, e * d, r.basin_options, sp.basin->step.step,
                                      sp.basin->step.method)
                   .simulation.summary.clipped_time > 0.0;
      };
      CHECK_FALSE(clipped(g.below));
      CHECK(clipped(g.radius));
    }
  }
  CHECK(r.points.back().basin->step.method == Integrator::Exponential);
}

TEST_CASE("a basin beyond the run budget even for the exponential integrator names the budget",
          "[analysis][region][exponential]") {
  const Scenario s = bantam_without_gust();
  RegionSweepOptions o = high_gain_sweep();
  o.scale_min = o.scale_max = 1e6;
  o.scale_steps = 1;
  o.settings.max_run_steps = 1000;  // the horizon takes 2·10⁴ steps of 1e-3 s
  const RegionSweepResult r = sweep_region(s, o);
  REQUIRE(r.points.size() == 1);
  REQUIRE(r.points[0].basin);
  CHECK(r.points[0].basin->status == BasinStatus::NotSimulated);
  CHECK_THAT(r.points[0].basin->message, Catch::Matchers::Contains("exponential") &&
                                             Catch::Matchers::Contains("region.max_run_steps = 1000"));
  CHECK_FALSE(r.points[0].reference);
}

TEST_CASE("exponential and RK4 basins agree where RK4 is affordable", "[analysis][region][exponential]") {
  Scenario s = bantam_without_gust();
  s.gains.k_s *= 1e3;
  BasinOptions o;
  o.directions = 2;
  o.threads = 2;
  const BasinResult rk4 = simulated_basin(s, s.theta_hat, o);
  REQUIRE(rk4.step.method == Integrator::Rk4);
  o.simulation.integrator = Integrator::Exponential;
  const BasinResult exponential = simulated_basin(s, s.theta_hat, o);
  REQUIRE(exponential.step.method == Integrator::Exponential);
  REQUIRE(rk4.directions.size() == exponential.directions.size());
  for (std::size_t k = 0; k < rk4.directions.size(); ++k) {
    const BasinDirection& a = rk4.directions[k];
    const BasinDirection& b = exponential.directions[k];
    INFO("direction " << k);
    CHECK(a.status == b.status);
    // Each bracket [radius, failing] is the boundary to the bisection tolerance: they overlap
    // within a step's worth of slack.
    if (std::isfinite(a.failing) && std::isfinite(b.failing)) {
      CHECK(a.radius <= 1.05 * b.failing);
      CHECK(b.radius <= 1.05 * a.failing);
    }
  }
}

TEST_CASE("the region of a sampled controller is that of the continuous one, as its report says",
          "[analysis][region][exponential]") {
  // Both integrators of the sweep (the batched RK4 and simulate()'s exponential one) must run
  // the continuous controller: the same basins to the bit, with or without a sample period.
  const Scenario s = bantam_without_gust();
  RegionSweepOptions o = high_gain_sweep();
  o.scale_min = 1.0;
  o.scale_steps = 2;
  Scenario sampled = s;
  sampled.controller.sample_period = 0.05;
  sampled.controller.delay = 0.01;
  const RegionSweepResult a = sweep_region(s, o), b = sweep_region(sampled, o);
  CHECK_FALSE(a.sampled_controller);
  CHECK(b.sampled_controller);
  REQUIRE(a.points.size() == b.points.size());
  bool exponential = false;
  for (std::size_t k = 0; k < a.points.size(); ++k) {
    REQUIRE(a.points[k].basin);
    REQUIRE(b.points[k].basin);
    CHECK(a.points[k].basin->min_radius == b.points[k].basin->min_radius);
    CHECK(a.points[k].basin_worst->min_radius == b.points[k].basin_worst->min_radius);
    exponential = exponential || a.points[k].basin->step.method == Integrator::Exponential;
  }
  CHECK(exponential);
}

TEST_CASE("batched exponential searches, basin and guard clip, find what the scalar searches find",
          "[analysis][basin][batch][exponential]") {
  // The high-gain loop (k_s × 1e4: RK4's stable step is beyond the run budget), 4 s runs; the
  // 6 axes and 2 random directions.  Second method: one simulate() (scalar ETD2RK) per run.
  Scenario s = bantam_without_gust();
  s.gains.k_s *= 1e4;
  BasinOptions o;
  o.simulation.horizon = 4.0;
  o.simulation.integrator = Integrator::Exponential;
  o.directions = 8;
  o.max_radius = 64.0;
  o.relative_tolerance = 0.05;
  o.threads = 2;
  o.batched = false;
  const BasinResult scalar = simulated_basin(s, s.theta_hat, o);
  o.batched = true;
  const BasinResult batched = simulated_basin(s, s.theta_hat, o);
  REQUIRE(batched.step.method == Integrator::Exponential);
  REQUIRE(batched.directions.size() == scalar.directions.size());
  int bracketed = 0;
  for (std::size_t k = 0; k < scalar.directions.size(); ++k) {
    INFO("direction " << k);
    check_same_search(batched.directions[k], scalar.directions[k]);
    bracketed += scalar.directions[k].status == BasinDirectionStatus::Bracketed ? 1 : 0;
  }
  CHECK(bracketed > 0);
  // The guard-clip searches along the same directions, batched and one by one.
  const Eigen::MatrixXd D = basin_directions(3, o.directions, o.seed);
  std::vector<DirectionTask> tasks;
  for (int k = 0; k < o.directions; ++k) tasks.push_back({&s, &s.theta_hat, D.col(k), batched.step.step, batched.step.method});
  const std::vector<GuardClipDirection> clips = search_guard_clips(tasks, o);
  REQUIRE(clips.size() == tasks.size());
  int finite = 0;
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    INFO("guard clip, direction " << k);
    const GuardClipDirection one = search_guard_clip(s, s.theta_hat, D.col(static_cast<Eigen::Index>(k)), o, batched.step);
    CHECK(clips[k].radius == one.radius);
    CHECK(clips[k].below == one.below);
    CHECK(clips[k].simulations == one.simulations);
    finite += std::isfinite(one.radius) && one.below > 0.0 ? 1 : 0;
  }
  CHECK(finite > 0);
}

TEST_CASE("the region sweep on the batched kernel gives the reference path's results, bit for bit",
          "[analysis][region][batch][exponential]") {
  // Scales where RK4 is kept and where the exponential integrator takes over; second method:
  // one simulate() per run (RegionSweepOptions::batched off).
  const Scenario s = bantam_without_gust();
  RegionSweepOptions o = high_gain_sweep();
  o.simulation.horizon = 8.0;
  const RegionSweepResult batched = sweep_region(s, o);
  o.batched = false;
  const RegionSweepResult scalar = sweep_region(s, o);
  REQUIRE(batched.points.size() == scalar.points.size());
  bool exponential = false;
  for (std::size_t k = 0; k < scalar.points.size(); ++k) {
    const RegionScalePoint& a = batched.points[k];
    const RegionScalePoint& b = scalar.points[k];
    INFO("c = " << b.scale);
    REQUIRE(a.basin);
    REQUIRE(b.basin);
    exponential = exponential || b.basin->step.method == Integrator::Exponential;
    for (const auto& [x, y] : {std::pair{&*a.basin, &*b.basin}, std::pair{&*a.basin_worst, &*b.basin_worst}}) {
      CHECK(x->min_radius == y->min_radius);
      CHECK(x->simulations == y->simulations);
      REQUIRE(x->directions.size() == y->directions.size());
      for (std::size_t d = 0; d < y->directions.size(); ++d) check_same_search(x->directions[d], y->directions[d]);
    }
    REQUIRE(a.guard_clip);
    REQUIRE(b.guard_clip);
    for (std::size_t d = 0; d < b.guard_clip->directions.size(); ++d) {
      CHECK(a.guard_clip->directions[d].radius == b.guard_clip->directions[d].radius);
      CHECK(a.guard_clip->directions[d].below == b.guard_clip->directions[d].below);
    }
    REQUIRE(a.reference);
    REQUIRE(b.reference);
    CHECK(a.reference->peak_u == b.reference->peak_u);
    CHECK(a.reference->clipped_time == b.reference->clipped_time);
    CHECK(a.reference->tail_max_error == b.reference->tail_max_error);
  }
  CHECK(exponential);
}

TEST_CASE("where the run from e(0) = 0 clips, the guard-clip radius is 0 along every direction, without a search",
          "[analysis][basin][batch]") {
  // Bantam with its gust clips the guard with no initial error (the gust alone drives u_d to
  // the ceiling); without the gust it does not.  Second method: simulate() from x(0) = x_m(0),
  // and a run from a small radius along each direction, which clips too.
  for (const bool gust : {true, false}) {
    Scenario s = testing::bantam();
    s.gust.enabled = gust;
    BasinOptions o;
    o.simulation.horizon = 6.0;
    o.directions = 4;
    o.max_radius = 64.0;
    o.relative_tolerance = 0.05;
    o.threads = 2;
    const StableStep step = basin_step(s, s.theta_hat, o);
    SimulationOptions so;
    so.settings = o.simulation;
    so.settings.step = step.step;
    so.settings.integrator = step.method;
    so.recording = SeriesRecording::Off;
    Scenario at_origin = s;
    at_origin.x0 = s.xm0;
    const bool clips = simulate(at_origin, s.theta_hat, so).summary.clipped_time > 0.0;
    INFO("gust " << gust);
    CHECK(clips == gust);
    const Eigen::MatrixXd D = basin_directions(s.n(), o.directions, o.seed);
    std::vector<DirectionTask> tasks;
    for (int k = 0; k < o.directions; ++k) tasks.push_back({&s, &s.theta_hat, D.col(k), step.step, step.method});
    for (const bool batched : {true, false}) {
      o.batched = batched;
      const std::vector<GuardClipDirection> found = search_guard_clips(tasks, o);
      REQUIRE(found.size() == tasks.size());
      for (std::size_t k = 0; k < found.size(); ++k) {
        const GuardClipDirection one = search_guard_clip(s, s.theta_hat, D.col(static_cast<Eigen::Index>(k)), o, step);
        CHECK(found[k].at_origin == clips);
        CHECK(one.at_origin == clips);
        CHECK(found[k].radius == one.radius);
        CHECK(found[k].below == one.below);
        CHECK(found[k].simulations == one.simulations);
        if (clips) {
          CHECK(found[k].radius == 0.0);
          CHECK(found[k].simulations == 1);
          const Eigen::VectorXd e0 = 1e-3 * D.col(static_cast<Eigen::Index>(k));
          CHECK(simulate_initial_error(s, s.theta_hat, e0, o, step.step, step.method).simulation.summary.clipped_time > 0.0);
        } else {
          CHECK(found[k].radius > 0.0);
        }
      }
      const GuardClipResult r = summarize_guard_clip(found, o);
      CHECK((r.message.find("e(0) = 0") != std::string::npos) == clips);
    }
  }
}
