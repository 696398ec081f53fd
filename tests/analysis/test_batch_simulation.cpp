// The batched RK4 kernel against the scalar reference simulate(): every summary field within
// 1e-12 relative (the promise) and, for n ≤ 3, the same bits (both paths perform the same
// operations); and the same bits for any batch size, lane position, thread count and
// instruction set.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "analysis/simulation/batch_simulation.hpp"
#include "analysis/simulation/monte_carlo.hpp"
#include "analysis/simulation/sampled_data.hpp"
#include "analysis/simulation/simulation.hpp"
#include "model/enum_names.hpp"
#include "model/input_error.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

namespace {

/// The accuracy promised against simulate(): relative, per field.
constexpr double kRelative = 1e-12;

/// Batched options for `settings` (default: the defaults, e.g. the preset's 1 ms RK4 step).
BatchSimulationOptions batch_for(double horizon, SimulationSettings settings = {}) {
  BatchSimulationOptions o;
  o.simulation = settings;
  o.simulation.horizon = horizon;
  return o;
}

/// simulate() with the same settings and tail fraction, no series.
SimulationResult scalar(const Scenario& s, const SjaParameters& theta, const BatchSimulationOptions& b) {
  SimulationOptions o;
  o.settings = b.simulation;
  o.tail_fraction = b.tail_fraction;
  o.recording = SeriesRecording::Off;
  return simulate(s, theta, o);
}

/// |a − b| ≤ kRelative·|a|, or both the same infinity.
void check_close(double batched, double scalar, const char* field) {
  INFO(field << ": batched " << batched << ", scalar " << scalar);
  if (std::isinf(scalar)) CHECK(batched == scalar);
  else CHECK_THAT(batched, Catch::Matchers::WithinRel(scalar, kRelative) || Catch::Matchers::WithinAbs(scalar, 0.0));
}

void check_close(const SimulationSummary& b, const SimulationSummary& s) {
  check_close(b.final_error, s.final_error, "final_error");
  check_close(b.tail_max_error, s.tail_max_error, "tail_max_error");
  check_close(b.rms_error, s.rms_error, "rms_error");
  check_close(b.max_error, s.max_error, "max_error");
  check_close(b.peak_u, s.peak_u, "peak_u");
  check_close(b.peak_v, s.peak_v, "peak_v");
  check_close(b.clipped_time, s.clipped_time, "clipped_time");
  check_close(b.end_time, s.end_time, "end_time");
  CHECK(b.steps == s.steps);
  CHECK(b.rejected_steps == 0);
  CHECK(b.forced_steps == 0);
}

/// Bit-identity of two summaries (== on every field; infinities compare equal).
void check_same_bits(const SimulationSummary& a, const SimulationSummary& b) {
  CHECK(a.final_error == b.final_error);
  CHECK(a.tail_max_error == b.tail_max_error);
  CHECK(a.rms_error == b.rms_error);
  CHECK(a.max_error == b.max_error);
  CHECK(a.peak_u == b.peak_u);
  CHECK(a.peak_v == b.peak_v);
  CHECK(a.clipped_time == b.clipped_time);
  CHECK(a.end_time == b.end_time);
  CHECK(a.steps == b.steps);
}

std::vector<SjaParameters> monte_carlo_draws(const Scenario& s, int count, std::uint64_t seed) {
  std::vector<SjaParameters> cases;
  for (int k = 0; k < count; ++k)
    cases.push_back(draw_case(s, scenario_deviation_box(s), seed, static_cast<std::uint64_t>(k)));
  return cases;
}

std::vector<BatchKernel> supported_kernels() {
  std::vector<BatchKernel> ks;
  for (BatchKernel k : {BatchKernel::Avx512, BatchKernel::Avx2, BatchKernel::Generic})
    if (batch_kernel_supported(k)) ks.push_back(k);
  return ks;
}

/// A 2-state, 3-array loop with a gust: a size the kernel has no specialization for.
Scenario small_2x3() {
  return parse_scenario(R"(
[scenario]
name = "small-2x3"
[plant]
A = [[-1.0, 0.5], [0.0, -2.0]]
B = [[1.0, 0.0, 0.5], [0.0, 1.0, -0.5]]
[sja]
theta1_hat = [10, 11, 12]
theta2_hat = [5, 5, 5]
[reference]
A_m = [[-2.0, 0.0], [0.0, -3.0]]
B_m = [1.0, 1.0]
input = { kind = "sine", amplitude = 1.0, frequency = 0.5 }
[gust]
enabled = true
U_ds = 5.0
H = 10.0
V0 = 20.0
onset = 1.0
direction = [0.5, -0.3]
[gains]
k_s = 1.5
beta = [0.5, 0.5]
gamma = 1.0
[uncertainty]
theta1_deviation = 0.3
theta2_deviation = 0.3
[initial]
x0 = [0.5, -0.5]
)",
                        "small-2x3.toml");
}

/// A 4-state, 6-array loop: the other compile-time specialization of the kernel.
Scenario loop_4x6() {
  return parse_scenario(R"(
[scenario]
name = "loop-4x6"
[plant]
A = [[-3.0, 0.2, 0.0, 0.1], [0.0, -2.0, 0.3, 0.0], [0.1, 0.0, -4.0, 0.2], [0.0, 0.1, 0.0, -1.5]]
B = [[1.0, -1.0, 0.2, 0.0, 0.3, -0.3], [0.0, 0.5, 1.0, -0.5, 0.0, 0.2],
     [0.3, 0.0, -0.2, 1.0, 0.5, 0.0], [0.0, 0.2, 0.0, 0.1, 1.0, 1.0]]
[sja]
theta1_hat = [20, 18, 16, 14, 12, 10]
theta2_hat = [9, 8, 7, 6, 6, 5]
[reference]
A_m = [[-3.0, 0.0, 0.0, 0.0], [0.0, -2.5, 0.0, 0.0], [0.0, 0.0, -4.0, 0.0], [0.0, 0.0, 0.0, -2.0]]
B_m = [1.0, -0.5, 0.3, 0.8]
input = { kind = "sine", amplitude = 1.0, frequency = 0.7 }
[gains]
k_s = [1.0, 1.0, 1.0, 1.0]
beta = [0.4, 0.4, 0.4, 0.4]
gamma = 0.5
[uncertainty]
theta1_deviation = 0.3
theta2_deviation = 0.3
[initial]
x0 = [0.2, -0.1, 0.1, 0.0]
)",
                        "loop-4x6.toml");
}

}  // namespace

TEST_CASE("batched summaries match simulate() for every batch size", "[analysis][batch]") {
  const Scenario s = testing::bantam();
  const BatchSimulationOptions o = batch_for(5.0);
  const std::vector<SjaParameters> all = monte_carlo_draws(s, 20, 11);
  std::vector<SimulationSummary> reference;
  for (const SjaParameters& theta : all) {
    const SimulationResult r = scalar(s, theta, o);
    REQUIRE(r.status == SimulationStatus::Completed);
    reference.push_back(r.summary);
  }
  for (int size : {1, 3, 8, 20}) {
    DYNAMIC_SECTION("batch of " << size) {
      // Cases 20 − size … 19, so that each case sits at another lane than in the batch of 20.
      const std::span<const SjaParameters> cases(all.data() + (20 - size), static_cast<std::size_t>(size));
      const BatchSimulationResult r = simulate_batch(s, cases, o);
      REQUIRE(r.cases.size() == static_cast<std::size_t>(size));
      CHECK(r.diverged == 0);
      for (int c = 0; c < size; ++c) {
        INFO("case " << 20 - size + c);
        CHECK(r.cases[static_cast<std::size_t>(c)].status == SimulationStatus::Completed);
        const SimulationSummary& expected = reference[static_cast<std::size_t>(20 - size + c)];
        check_close(r.cases[static_cast<std::size_t>(c)].summary, expected);
        // Stronger than promised for every size: for n ≤ 3 the two paths add in the same order.
        check_same_bits(r.cases[static_cast<std::size_t>(c)].summary, expected);
      }
    }
  }
}

TEST_CASE("a case gives the same bits in any batch, on any thread count and kernel", "[analysis][batch]") {
  const Scenario s = testing::bantam();
  const std::vector<SjaParameters> all = monte_carlo_draws(s, 20, 5);
  BatchSimulationOptions o = batch_for(3.0);
  o.threads = 1;
  const BatchSimulationResult reference = simulate_batch(s, all, o);
  for (BatchKernel kernel : supported_kernels()) {
    for (int threads : {1, 2}) {
      DYNAMIC_SECTION(to_string(kernel) << ", " << threads << " thread(s)") {
        o.kernel = kernel;
        o.threads = threads;
        const BatchSimulationResult r = simulate_batch(s, all, o);
        CHECK(r.kernel == kernel);
        for (std::size_t c = 0; c < all.size(); ++c) check_same_bits(r.cases[c].summary, reference.cases[c].summary);
        // Odd batch sizes and offsets move each case to other lanes and groups.
        for (std::size_t first : {std::size_t{3}, std::size_t{13}}) {
          const BatchSimulationResult part = simulate_batch(s, std::span(all).subspan(first, 5), o);
          for (std::size_t c = 0; c < 5; ++c)
            check_same_bits(part.cases[c].summary, reference.cases[first + c].summary);
        }
      }
    }
  }
}

TEST_CASE("replaying one case through the batched kernel gives its numbers", "[analysis][batch]") {
  const Scenario s = testing::bantam();
  const BatchSimulationOptions o = batch_for(4.0);
  const std::vector<SjaParameters> all = monte_carlo_draws(s, 12, 7);
  const BatchSimulationResult r = simulate_batch(s, all, o);
  for (std::size_t k : {std::size_t{0}, std::size_t{5}, std::size_t{11}}) {
    const SimulationResult one = simulate_batched(s, all[k], o);
    CHECK(one.status == SimulationStatus::Completed);
    CHECK(one.theta.theta1 == all[k].theta1);
    CHECK(one.series.samples() == 0);
    CHECK(one.settings.horizon == o.simulation.horizon);
    check_same_bits(one.summary, r.cases[k].summary);
  }
}

TEST_CASE("a size without specialization (n = 2, m = 3) matches simulate()", "[analysis][batch]") {
  const Scenario s = small_2x3();
  REQUIRE(s.n() == 2);
  REQUIRE(s.m() == 3);
  const BatchSimulationOptions options = batch_for(6.0);
  const std::vector<SjaParameters> all = monte_carlo_draws(s, 7, 3);
  const BatchSimulationResult reference = simulate_batch(s, all, options);
  for (std::size_t c = 0; c < all.size(); ++c) {
    const SimulationResult expected = scalar(s, all[c], options);
    CHECK(reference.cases[c].status == expected.status);
    check_close(reference.cases[c].summary, expected.summary);
    check_same_bits(reference.cases[c].summary, expected.summary);
  }
  for (BatchKernel kernel : supported_kernels()) {
    BatchSimulationOptions o = options;
    o.kernel = kernel;
    const BatchSimulationResult r = simulate_batch(s, all, o);
    for (std::size_t c = 0; c < all.size(); ++c) check_same_bits(r.cases[c].summary, reference.cases[c].summary);
  }
}

TEST_CASE("the n = 4, m = 6 specialization matches simulate()", "[analysis][batch]") {
  const Scenario s = loop_4x6();
  const BatchSimulationOptions options = batch_for(5.0);
  const std::vector<SjaParameters> all = monte_carlo_draws(s, 9, 4);
  const BatchSimulationResult reference = simulate_batch(s, all, options);
  for (std::size_t c = 0; c < all.size(); ++c) {
    const SimulationResult expected = scalar(s, all[c], options);
    CHECK(expected.status == SimulationStatus::Completed);
    CHECK(expected.summary.clipped_time < expected.summary.end_time);
    CHECK(reference.cases[c].status == expected.status);
    // 1e-12, not the bits: for n = 4 Eigen sums the squared norm in another order.
    check_close(reference.cases[c].summary, expected.summary);
  }
  for (BatchKernel kernel : supported_kernels()) {
    BatchSimulationOptions o = options;
    o.kernel = kernel;
    const BatchSimulationResult r = simulate_batch(s, all, o);
    for (std::size_t c = 0; c < all.size(); ++c) check_same_bits(r.cases[c].summary, reference.cases[c].summary);
  }
}

TEST_CASE("a diverging lane stops with simulate()'s summary; the others are unaffected", "[analysis][batch]") {
  const Scenario s = testing::bantam();
  const BatchSimulationOptions o = batch_for(12.0);
  std::vector<SjaParameters> cases = monte_carlo_draws(s, 10, 2);
  // A reversed actuator (θ1* < 0, so λ = θ1*/θ̂1 < 0) turns the feedback positive: the loop is
  // unstable and leaves the divergence bound, the stronger reversal first.
  cases[1].theta1 = -s.theta_hat.theta1;
  cases[6].theta1 = -0.2 * s.theta_hat.theta1;
  // A huge θ2* is a constant forcing that takes x beyond the bound within a few steps.
  cases[9].theta2(2) = 1e9;
  const BatchSimulationResult r = simulate_batch(s, cases, o);
  CHECK(r.diverged == 3);
  for (std::size_t c = 0; c < cases.size(); ++c) {
    INFO("case " << c);
    const SimulationResult expected = scalar(s, cases[c], o);
    const bool diverges = c == 1 || c == 6 || c == 9;
    CHECK(expected.status == (diverges ? SimulationStatus::Diverged : SimulationStatus::Completed));
    CHECK(r.cases[c].status == expected.status);
    check_close(r.cases[c].summary, expected.summary);
    check_same_bits(r.cases[c].summary, expected.summary);
    if (diverges) {
      CHECK(r.cases[c].summary.end_time < o.simulation.horizon);
      CHECK(std::isinf(r.cases[c].summary.final_error));
    }
    // Alone, the case gives the same bits as beside the diverging lanes.
    check_same_bits(simulate_batched(s, cases[c], o).summary, r.cases[c].summary);
  }
  // The two reversals diverge at different times, so lanes stop independently.
  CHECK(r.cases[1].summary.end_time < r.cases[6].summary.end_time);
  // simulate()'s message for a diverged case.
  const SimulationResult alone = scalar(s, cases[6], o);
  const SimulationResult batched =
      to_simulation_result(r.cases[6], cases[6], o.simulation, RunStepCheck(s, o.simulation)(cases[6]));
  CHECK(batched.message == alone.message);
  CHECK(batched.step_stability == alone.step_stability);
}

TEST_CASE("a case that clips the guard reports the guard's v and the clipped time", "[analysis][batch]") {
  const Scenario s = testing::bantam();
  const BatchSimulationOptions o = batch_for(4.0);
  // Larger true effectiveness makes the controller push u_d into the guard (6) for longer.
  SjaParameters theta = s.theta_hat;
  theta.theta1 *= 3.0;
  const SimulationResult one = simulate_batched(s, theta, o);
  const SimulationSummary expected = scalar(s, theta, o).summary;
  check_close(one.summary, expected);
  REQUIRE(one.summary.clipped_time > 0.0);
  // peak v is computed per step in its division form by simulate(), and from max u_d by the
  // kernel (v is increasing in u_d); when the guard clipped, u_d = θ̂2 − ε_sat at its ceiling,
  // so the peak is max_j θ̂1_j/(θ̂2_j − (θ̂2_j − ε_sat)) ≥ θ̂1_j/ε_sat up to rounding.
  CHECK(one.summary.peak_v == expected.peak_v);
  const double eps = s.controller.epsilon_sat;
  double guard_v = 0.0;
  for (int j = 0; j < s.m(); ++j)
    guard_v = std::max(guard_v, s.theta_hat.theta1(j) / (s.theta_hat.theta2(j) - (s.theta_hat.theta2(j) - eps)));
  CHECK(one.summary.peak_v <= guard_v);
  CHECK(one.summary.peak_v >= s.theta_hat.theta1.minCoeff() / eps * (1.0 - 1e-12));
}

TEST_CASE("the 1-state loop (dynamic size) diverges as in simulate()", "[analysis][batch]") {
  const Configuration c = testing::unstable_scalar();
  BatchSimulationOptions o;
  o.simulation = c.run.simulation;
  const SimulationResult one = simulate_batched(c.scenario, c.scenario.theta_hat, o);
  const SimulationResult expected = scalar(c.scenario, c.scenario.theta_hat, o);
  CHECK(expected.status == SimulationStatus::Diverged);
  CHECK(one.status == SimulationStatus::Diverged);
  CHECK(one.message == expected.message);
  check_close(one.summary, expected.summary);
  check_same_bits(one.summary, expected.summary);
}

/// The scenario with x(0) replaced, as the basin search forms it (x_m(0) + e0).
Scenario starting_at(const Scenario& s, const Eigen::VectorXd& x0) {
  Scenario out = s;
  out.x0 = x0;
  return out;
}

TEST_CASE("per-case initial states: each lane is simulate() from its own x(0)", "[analysis][batch][basin]") {
  // The basin search runs one initial error per lane (analysis/region/basin.hpp).
  for (const bool specialized : {true, false}) {
    DYNAMIC_SECTION((specialized ? "bantam (n = 3, specialized)" : "2x3 (dynamic size)")) {
      const Scenario s = specialized ? testing::bantam() : small_2x3();
      const BatchSimulationOptions o = batch_for(4.0);
      const std::vector<SjaParameters> thetas = monte_carlo_draws(s, 7, 3);
      std::vector<Eigen::VectorXd> x0;
      for (int c = 0; c < 7; ++c) {
        Eigen::VectorXd e = Eigen::VectorXd::Zero(s.n());
        e(c % s.n()) = (c % 2 == 0 ? 1.0 : -1.0) * 0.05 * (c + 1);
        x0.push_back(s.xm0 + e);
      }
      const BatchSimulationResult r = BatchSimulator(s, o).run(thetas, x0);
      for (std::size_t c = 0; c < thetas.size(); ++c) {
        INFO("case " << c);
        const SimulationResult expected = scalar(starting_at(s, x0[c]), thetas[c], o);
        CHECK(r.cases[c].status == expected.status);
        check_close(r.cases[c].summary, expected.summary);
        if (specialized) check_same_bits(r.cases[c].summary, expected.summary);
        // The scenario's own x(0) gives other numbers: the lanes do use theirs.
        CHECK(r.cases[c].summary.max_error != scalar(s, thetas[c], o).summary.max_error);
      }
      // An empty span is the scenario's x(0) for every case.
      const BatchSimulationResult plain = BatchSimulator(s, o).run(thetas, {});
      for (std::size_t c = 0; c < thetas.size(); ++c)
        check_same_bits(plain.cases[c].summary, scalar(s, thetas[c], o).summary);
    }
  }
}

TEST_CASE("a lane diverging from its own x(0) restarts from it; the other lanes are unaffected",
          "[analysis][batch][basin]") {
  const Scenario s = testing::bantam();
  const BatchSimulationOptions o = batch_for(3.0);
  const std::vector<SjaParameters> thetas(5, s.theta_hat);
  std::vector<Eigen::VectorXd> x0(5, s.xm0);
  x0[1](0) += 0.1;
  x0[2](1) += 1e7;  // beyond the divergence bound after one step
  x0[4](2) -= 0.2;
  const BatchSimulationResult r = BatchSimulator(s, o).run(thetas, x0);
  for (std::size_t c = 0; c < 5; ++c) {
    INFO("case " << c);
    const SimulationResult expected = scalar(starting_at(s, x0[c]), thetas[c], o);
    CHECK(expected.status == (c == 2 ? SimulationStatus::Diverged : SimulationStatus::Completed));
    CHECK(r.cases[c].status == expected.status);
    check_same_bits(r.cases[c].summary, expected.summary);
  }
}

TEST_CASE("invalid batch options and cases are input errors", "[analysis][batch]") {
  const Scenario s = testing::bantam();
  BatchSimulationOptions o = batch_for(1.0);
  o.simulation.step = 0.0;
  CHECK_THROWS_AS(BatchSimulator(s, o), InputError);
  o = batch_for(1.0);
  o.tail_fraction = 1.5;
  CHECK_THROWS_AS(BatchSimulator(s, o), InputError);
  o = batch_for(1.0);
  o.simulation.divergence_bound = -1.0;
  CHECK_THROWS_AS(BatchSimulator(s, o), InputError);
  o = batch_for(1.0);
  o.simulation.integrator = Integrator::DormandPrince54;
  CHECK_THROWS_WITH(BatchSimulator(s, o), Catch::Contains("simulation.integrator"));
  const BatchSimulator sim(s, batch_for(1.0));
  SjaParameters wrong{Eigen::VectorXd::Ones(2), Eigen::VectorXd::Ones(2)};
  CHECK_THROWS_AS(sim.run(std::span(&wrong, 1)), InputError);
  CHECK(sim.run({}).cases.empty());
  // One initial state per case, n entries each.
  const std::vector<SjaParameters> two(2, s.theta_hat);
  CHECK_THROWS_AS(sim.run(two, std::vector<Eigen::VectorXd>(1, s.x0)), InputError);
  CHECK_THROWS_AS(sim.run(two, std::vector<Eigen::VectorXd>(2, Eigen::VectorXd::Zero(2))), InputError);
}

TEST_CASE("the Monte Carlo study runs the batched kernel; case K replays alone", "[analysis][batch][montecarlo]") {
  const Scenario s = testing::bantam();
  MonteCarloOptions o;
  o.simulation.horizon = 4.0;
  o.settings.cases = 11;
  o.settings.seed = 21;
  o.threads = 2;
  const MonteCarloResult r = run_monte_carlo(s, o);
  o.threads = 1;
  const MonteCarloResult one_thread = run_monte_carlo(s, o);
  BatchSimulationOptions replay;
  replay.simulation = o.simulation;
  replay.tail_fraction = o.settings.criterion.tail_fraction;
  for (std::int64_t k : {0, 4, 10}) {
    INFO("case " << k);
    const MonteCarloCase& c = r.cases[static_cast<std::size_t>(k)];
    const SjaParameters theta = draw_case(s, scenario_deviation_box(s), o.settings.seed, static_cast<std::uint64_t>(k));
    CHECK(c.simulation.theta.theta1 == theta.theta1);
    CHECK(c.simulation.series.samples() == 0);
    // `simulate --case K`: the same numbers through a batch of one.
    check_same_bits(simulate_batched(s, theta, replay).summary, c.simulation.summary);
    check_same_bits(one_thread.cases[static_cast<std::size_t>(k)].simulation.summary, c.simulation.summary);
    check_close(c.simulation.summary, scalar(s, theta, replay).summary);
  }
  // With the time series kept, the study runs simulate() (the batched path records none).
  o.settings.cases = 2;
  o.recording = SeriesRecording::Record;
  const MonteCarloResult with_series = run_monte_carlo(s, o);
  CHECK(with_series.cases[1].simulation.series.samples() > 0);
  check_same_bits(with_series.cases[1].simulation.summary, r.cases[1].simulation.summary);
}

namespace {

/// Every matrix of two series, bit for bit (memcmp, so that −0 and +0 differ).
template <typename M>
bool same_bits(const M& a, const M& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(typename M::Scalar) * static_cast<std::size_t>(a.size())) == 0;
}

void check_same_series(const TimeSeries& a, const TimeSeries& b) {
  CHECK(a.samples() == b.samples());
  CHECK(same_bits(a.t, b.t));
  CHECK(same_bits(a.x, b.x));
  CHECK(same_bits(a.xm, b.xm));
  CHECK(same_bits(a.e, b.e));
  CHECK(same_bits(a.f, b.f));
  CHECK(same_bits(a.u_d, b.u_d));
  CHECK(same_bits(a.u, b.u));
  CHECK(same_bits(a.v, b.v));
  CHECK(same_bits(a.clipped, b.clipped));
}

}  // namespace

TEST_CASE("recorded on the batched kernel, every case's time series is simulate()'s, bit for bit",
          "[analysis][batch]") {
  // Second method: simulate() with recording, case by case.  Shapes: the two fixed-size
  // specializations (3, 6) and (4, 6), dynamic sizes (2, 3) and the 1-state loop; gust on and
  // off; record intervals on and off the step grid; diverging and clipping cases; every kernel.
  struct Setup {
    Scenario s;
    double horizon, record_interval;
  };
  std::vector<Setup> setups;
  setups.push_back({testing::bantam(), 6.0, 1e-2});
  Scenario calm = testing::bantam();
  calm.gust.enabled = false;
  setups.push_back({calm, 3.0, 7e-3});
  setups.push_back({small_2x3(), 4.0, 2.5e-3});
  setups.push_back({loop_4x6(), 3.0, 1e-2});
  setups.push_back({testing::unstable_scalar().scenario, 3.0, 1e-2});
  for (const Setup& st : setups) {
    const Scenario& s = st.s;
    std::vector<SjaParameters> cases = monte_carlo_draws(s, 11, 5);
    cases[3].theta1 = -s.theta_hat.theta1;  // diverges
    cases[7].theta1 = 3.0 * s.theta_hat.theta1;  // pushes u_d into the guard
    for (BatchKernel kernel : supported_kernels()) {
      BatchSimulationOptions o = batch_for(st.horizon);
      o.simulation.record_interval = st.record_interval;
      o.recording = SeriesRecording::Record;
      o.kernel = kernel;
      const BatchSimulationResult r = simulate_batch(s, cases, o);
      for (std::size_t c = 0; c < cases.size(); ++c) {
        INFO(s.name << ", case " << c << ", kernel " << to_string(kernel));
        SimulationOptions so;
        so.settings = o.simulation;
        so.tail_fraction = o.tail_fraction;
        so.recording = SeriesRecording::Record;
        const SimulationResult expected = simulate(s, cases[c], so);
        REQUIRE(expected.series.samples() > 1);
        CHECK(r.cases[c].status == expected.status);
        check_same_series(r.cases[c].series, expected.series);
      }
    }
  }
}

TEST_CASE("simulate_case runs a sampled controller as sampled, with or without its series", "[analysis][batch]") {
  // The batched kernel is the continuous loop's: a sampled controller must never reach it.
  Scenario s = testing::bantam();
  s.controller.sample_period = 0.018;
  SimulationOptions so;
  so.settings.horizon = 4.0;
  for (SeriesRecording rec : {SeriesRecording::Off, SeriesRecording::Record}) {
    so.recording = rec;
    const SimulationResult got = simulate_case(s, s.theta_hat, so);
    const SimulationResult sampled = simulate_sampled(s, s.theta_hat, so);
    Scenario continuous = s;
    continuous.controller.sample_period = 0.0;
    const SimulationResult cont = simulate(continuous, s.theta_hat, so);
    check_same_bits(got.summary, sampled.summary);
    CHECK(got.summary.max_error != cont.summary.max_error);
  }
}


TEST_CASE("every fixed-size specialization of the kernel, and sizes beside them, follow simulate()",
          "[analysis][batch]") {
  std::vector<std::pair<int, int>> sizes;
  for (const auto& nm : batch_kernel_sizes()) sizes.push_back(nm);
  sizes.push_back({1, 1});
  sizes.push_back({3, 5});
  sizes.push_back({5, 6});
  for (const auto& [n, m] : sizes) {
    const Scenario s = testing::shaped_loop(n, m);
    std::vector<SjaParameters> cases = monte_carlo_draws(s, 5, 3);
    cases[2].theta1 = 3.0 * s.theta_hat.theta1;  // into the guard
    BatchSimulationOptions o = batch_for(2.0);
    o.recording = SeriesRecording::Record;
    for (BatchKernel kernel : supported_kernels()) {
      o.kernel = kernel;
      const BatchSimulationResult r = simulate_batch(s, cases, o);
      for (std::size_t c = 0; c < cases.size(); ++c) {
        INFO("n = " << n << ", m = " << m << ", case " << c << ", kernel " << to_string(kernel));
        SimulationOptions so;
        so.settings = o.simulation;
        so.tail_fraction = o.tail_fraction;
        so.recording = SeriesRecording::Record;
        const SimulationResult expected = simulate(s, cases[c], so);
        check_close(r.cases[c].summary, expected.summary);
        if (n <= 3) check_same_bits(r.cases[c].summary, expected.summary);
        check_same_series(r.cases[c].series, expected.series);
      }
      // The fixed-size code and the run-time-size code: the same bits.
      o.fixed_sizes = false;
      const BatchSimulationResult d = simulate_batch(s, cases, o);
      o.fixed_sizes = true;
      for (std::size_t c = 0; c < cases.size(); ++c) {
        check_same_bits(d.cases[c].summary, r.cases[c].summary);
        check_same_series(d.cases[c].series, r.cases[c].series);
      }
    }
  }
}

TEST_CASE("the exponential integrator on the batched kernel: every case is simulate()'s, bit for bit",
          "[analysis][batch][exponential]") {
  // Second method: simulate() with the scalar ETD2RK, case by case.  Shapes: fixed sizes (3, 6)
  // and (4, 6), dynamic (2, 3) and (1, 1); the high-gain loop (k_s × 1e4, where RK4 would need a
  // step 100 times smaller); lanes with their own θ* (each its own step matrices) and lanes
  // sharing θ* but starting apart, so that some clip and others do not (the grouped products);
  // clipping and diverging cases; every kernel, fixed and run-time sizes.
  std::vector<Scenario> scenarios = {testing::bantam(), loop_4x6(), small_2x3(), testing::shaped_loop(1, 1)};
  for (Scenario& s : scenarios) {
    s.gains.k_s *= 1e4;
    // A low ceiling of the guard (6), θ̂2 − ε_sat, so that lanes clip at their own times.
    s.controller.epsilon_sat = 0.9 * s.theta_hat.theta2.minCoeff();
  }
  int mixed = 0, clipped = 0;  // the coverage, over the scenarios
  for (const Scenario& s : scenarios) {
    std::vector<SjaParameters> cases = monte_carlo_draws(s, 10, 9);
    cases[3].theta1 = -s.theta_hat.theta1;       // diverges
    cases[6].theta1 = 3.0 * s.theta_hat.theta1;  // into the guard
    std::vector<SjaParameters> shared(9, s.theta_hat);
    std::vector<Eigen::VectorXd> x0;
    for (int c = 0; c < 9; ++c) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(s.n());
      e(c % s.n()) = (c % 2 == 0 ? 1.0 : -1.0) * 0.1 * (c * c + 1);  // the larger ones clip
      x0.push_back(s.xm0 + e);
    }
    BatchSimulationOptions o = batch_for(4.0);
    o.simulation.integrator = Integrator::Exponential;
    o.simulation.record_interval = 7e-3;
    o.recording = SeriesRecording::Record;
    SimulationOptions so;
    so.settings = o.simulation;
    so.tail_fraction = o.tail_fraction;
    so.recording = SeriesRecording::Record;
    std::vector<SimulationResult> expected, expected_shared;
    for (const SjaParameters& theta : cases) expected.push_back(simulate(s, theta, so));
    for (std::size_t c = 0; c < shared.size(); ++c) expected_shared.push_back(simulate(starting_at(s, x0[c]), shared[c], so));
    INFO(s.name);
    CHECK(expected[3].status == SimulationStatus::Diverged);
    clipped += expected[6].summary.clipped_time > 0.0 ? 1 : 0;
    int clipping = 0;
    for (const SimulationResult& r : expected_shared) clipping += r.summary.clipped_time > 0.0 ? 1 : 0;
    mixed += clipping > 0 && clipping < 9 ? 1 : 0;
    for (BatchKernel kernel : supported_kernels()) {
      for (bool fixed : {true, false}) {
        o.kernel = kernel;
        o.fixed_sizes = fixed;
        const BatchSimulator sim(s, o);
        const BatchSimulationResult r = sim.run(cases);
        const BatchSimulationResult rs = sim.run(shared, x0);
        CHECK_THAT(r.message, Catch::Contains("exponential"));
        for (std::size_t c = 0; c < cases.size(); ++c) {
          INFO(s.name << ", case " << c << ", kernel " << to_string(kernel) << (fixed ? "" : ", run-time sizes"));
          CHECK(r.cases[c].status == expected[c].status);
          check_close(r.cases[c].summary, expected[c].summary);
          if (s.n() <= 3) check_same_bits(r.cases[c].summary, expected[c].summary);
          check_same_series(r.cases[c].series, expected[c].series);
        }
        for (std::size_t c = 0; c < shared.size(); ++c) {
          INFO(s.name << ", shared theta, start " << c << ", kernel " << to_string(kernel));
          CHECK(rs.cases[c].status == expected_shared[c].status);
          if (s.n() <= 3) check_same_bits(rs.cases[c].summary, expected_shared[c].summary);
          check_same_series(rs.cases[c].series, expected_shared[c].series);
        }
      }
    }
  }
  CHECK(clipped >= 2);
  CHECK(mixed >= 2);
}

TEST_CASE("a Monte Carlo study with the exponential integrator runs the batched kernel, as simulate() would",
          "[analysis][batch][exponential][montecarlo]") {
  Scenario s = testing::bantam();
  s.gains.k_s *= 1e4;
  MonteCarloOptions o;
  o.simulation.horizon = 1.0;
  o.simulation.integrator = Integrator::Exponential;
  o.settings.cases = 9;
  o.settings.seed = 4;
  o.threads = 2;
  const MonteCarloResult r = run_monte_carlo(s, o);
  for (std::int64_t k = 0; k < 9; ++k) {
    const MonteCarloCase& c = r.cases[static_cast<std::size_t>(k)];
    SimulationOptions so;
    so.settings = o.simulation;
    so.tail_fraction = o.settings.criterion.tail_fraction;
    check_same_bits(c.simulation.summary, simulate(s, c.simulation.theta, so).summary);
  }
}
