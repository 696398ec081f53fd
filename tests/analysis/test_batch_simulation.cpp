// The batched RK4 kernel against the scalar reference simulate(): every summary field within
// 1e-12 relative (the promise) and, for n ≤ 3, the same bits (both paths perform the same
// operations); and the same bits for any batch size, lane position, thread count and
// instruction set.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "analysis/batch_simulation.hpp"
#include "analysis/monte_carlo.hpp"
#include "analysis/simulation.hpp"
#include "model/enum_names.hpp"
#include "model/input_error.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

namespace {

/// The accuracy promised against simulate(): relative, per field.
constexpr double kRelative = 1e-12;

BatchSimulationOptions options_for(const Scenario& s) {
  return batch_simulation_options(s.simulation, s.montecarlo.tail_fraction);
}

SimulationSummary scalar_summary(const Scenario& s, const SjaParameters& theta, SimulationStatus& status) {
  SimulationOptions o;
  o.record_series = false;
  o.tail_fraction = s.montecarlo.tail_fraction;
  const SimulationResult r = simulate(s, theta, o);
  status = r.status;
  return r.summary;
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
    cases.push_back(draw_case(s, s.uncertainty.theta1_deviation, s.uncertainty.theta2_deviation, seed,
                              static_cast<std::uint64_t>(k)));
  return cases;
}

std::vector<BatchKernel> supported_kernels() {
  std::vector<BatchKernel> ks;
  for (BatchKernel k : {BatchKernel::Avx512, BatchKernel::Avx2, BatchKernel::Generic})
    if (batch_kernel_supported(k)) ks.push_back(k);
  return ks;
}

/// A 2-state, 3-array loop: a size the kernel has no specialization for.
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
[simulation]
horizon = 6.0
)",
                        "small-2x3.toml");
}

}  // namespace

TEST_CASE("batched summaries match simulate() for every batch size", "[analysis][batch]") {
  const Scenario s = testing::bantam(Mu1Sign::Convergent, 5.0);
  const std::vector<SjaParameters> all = monte_carlo_draws(s, 20, 11);
  std::vector<SimulationSummary> scalar;
  for (const SjaParameters& theta : all) {
    SimulationStatus status;
    scalar.push_back(scalar_summary(s, theta, status));
    REQUIRE(status == SimulationStatus::Completed);
  }
  for (int size : {1, 3, 8, 20}) {
    DYNAMIC_SECTION("batch of " << size) {
      // Cases 20 − size … 19, so that each case sits at another lane than in the batch of 20.
      const std::span<const SjaParameters> cases(all.data() + (20 - size), static_cast<std::size_t>(size));
      const BatchSimulationResult r = simulate_batch(s, cases, options_for(s));
      REQUIRE(r.cases.size() == static_cast<std::size_t>(size));
      CHECK(r.diverged == 0);
      for (int c = 0; c < size; ++c) {
        INFO("case " << 20 - size + c);
        CHECK(r.cases[static_cast<std::size_t>(c)].status == SimulationStatus::Completed);
        const SimulationSummary& expected = scalar[static_cast<std::size_t>(20 - size + c)];
        check_close(r.cases[static_cast<std::size_t>(c)].summary, expected);
        // Stronger than promised for every size: for n ≤ 3 the two paths add in the same order.
        check_same_bits(r.cases[static_cast<std::size_t>(c)].summary, expected);
      }
    }
  }
}

TEST_CASE("a case gives the same bits in any batch, on any thread count and kernel", "[analysis][batch]") {
  const Scenario s = testing::bantam(Mu1Sign::Convergent, 3.0);
  const std::vector<SjaParameters> all = monte_carlo_draws(s, 20, 5);
  BatchSimulationOptions o = options_for(s);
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
  const Scenario s = testing::bantam(Mu1Sign::Convergent, 4.0);
  const std::vector<SjaParameters> all = monte_carlo_draws(s, 12, 7);
  const BatchSimulationResult r = simulate_batch(s, all, options_for(s));
  for (std::size_t k : {std::size_t{0}, std::size_t{5}, std::size_t{11}}) {
    const SimulationResult one = simulate_batched(s, all[k], options_for(s));
    CHECK(one.status == SimulationStatus::Completed);
    CHECK(one.theta.theta1 == all[k].theta1);
    CHECK(one.series.samples() == 0);
    check_same_bits(one.summary, r.cases[k].summary);
  }
}

TEST_CASE("a size without specialization (n = 2, m = 3) matches simulate()", "[analysis][batch]") {
  const Scenario s = small_2x3();
  REQUIRE(s.n() == 2);
  REQUIRE(s.m() == 3);
  const std::vector<SjaParameters> all = monte_carlo_draws(s, 7, 3);
  const BatchSimulationResult reference = simulate_batch(s, all, options_for(s));
  for (std::size_t c = 0; c < all.size(); ++c) {
    SimulationStatus status;
    const SimulationSummary scalar = scalar_summary(s, all[c], status);
    CHECK(reference.cases[c].status == status);
    check_close(reference.cases[c].summary, scalar);
    check_same_bits(reference.cases[c].summary, scalar);
  }
  for (BatchKernel kernel : supported_kernels()) {
    BatchSimulationOptions o = options_for(s);
    o.kernel = kernel;
    const BatchSimulationResult r = simulate_batch(s, all, o);
    for (std::size_t c = 0; c < all.size(); ++c) check_same_bits(r.cases[c].summary, reference.cases[c].summary);
  }
}

TEST_CASE("a diverging lane stops with simulate()'s summary; the others are unaffected", "[analysis][batch]") {
  const Scenario s = testing::bantam(Mu1Sign::Convergent, 12.0);
  std::vector<SjaParameters> cases = monte_carlo_draws(s, 10, 2);
  // A reversed actuator (θ1* < 0, so λ = θ1*/θ̂1 < 0) turns the feedback positive: the loop is
  // unstable and leaves the divergence bound, the stronger reversal first.
  cases[1].theta1 = -s.theta_hat.theta1;
  cases[6].theta1 = -0.2 * s.theta_hat.theta1;
  // A huge θ2* is a constant forcing that takes x beyond the bound within a few steps.
  cases[9].theta2(2) = 1e9;
  const BatchSimulationResult r = simulate_batch(s, cases, options_for(s));
  CHECK(r.diverged == 3);
  for (std::size_t c = 0; c < cases.size(); ++c) {
    INFO("case " << c);
    SimulationStatus status;
    const SimulationSummary scalar = scalar_summary(s, cases[c], status);
    const bool diverges = c == 1 || c == 6 || c == 9;
    CHECK(status == (diverges ? SimulationStatus::Diverged : SimulationStatus::Completed));
    CHECK(r.cases[c].status == status);
    check_close(r.cases[c].summary, scalar);
    check_same_bits(r.cases[c].summary, scalar);
    if (diverges) {
      CHECK(r.cases[c].summary.end_time < s.simulation.horizon);
      CHECK(std::isinf(r.cases[c].summary.final_error));
    }
    // Alone, the case gives the same bits as beside the diverging lanes.
    check_same_bits(simulate_batched(s, cases[c], options_for(s)).summary, r.cases[c].summary);
  }
  // The two reversals diverge at different times, so lanes stop independently.
  CHECK(r.cases[1].summary.end_time < r.cases[6].summary.end_time);
  // simulate()'s message for a diverged case.
  SimulationOptions so;
  so.record_series = false;
  so.tail_fraction = s.montecarlo.tail_fraction;
  CHECK(to_simulation_result(r.cases[6], cases[6], s.simulation.divergence_bound).message ==
        simulate(s, cases[6], so).message);
}

TEST_CASE("a case that clips the guard reports the guard's v and the clipped time", "[analysis][batch]") {
  const Scenario s = testing::bantam(Mu1Sign::Convergent, 4.0);
  // Larger true effectiveness makes the controller push u_d into the guard (6) for longer.
  SjaParameters theta = s.theta_hat;
  theta.theta1 *= 3.0;
  const SimulationResult one = simulate_batched(s, theta, options_for(s));
  SimulationStatus status;
  const SimulationSummary scalar = scalar_summary(s, theta, status);
  check_close(one.summary, scalar);
  REQUIRE(one.summary.clipped_time > 0.0);
  // peak v is computed per step in its division form by simulate(), and from max u_d by the
  // kernel (v is increasing in u_d); when the guard clipped, u_d = θ̂2 − ε_sat at its ceiling,
  // so the peak is max_j θ̂1_j/(θ̂2_j − (θ̂2_j − ε_sat)) ≥ θ̂1_j/ε_sat up to rounding.
  CHECK(one.summary.peak_v == scalar.peak_v);
  const double eps = s.controller.epsilon_sat;
  double guard_v = 0.0;
  for (int j = 0; j < s.m(); ++j)
    guard_v = std::max(guard_v, s.theta_hat.theta1(j) / (s.theta_hat.theta2(j) - (s.theta_hat.theta2(j) - eps)));
  CHECK(one.summary.peak_v <= guard_v);
  CHECK(one.summary.peak_v >= s.theta_hat.theta1.minCoeff() / eps * (1.0 - 1e-12));
}

TEST_CASE("the 1-state loop (dynamic size) diverges as in simulate()", "[analysis][batch]") {
  const Scenario s = testing::unstable_scalar();
  const SimulationResult one = simulate_batched(s, s.theta_hat, options_for(s));
  SimulationStatus status;
  const SimulationSummary scalar = scalar_summary(s, s.theta_hat, status);
  CHECK(status == SimulationStatus::Diverged);
  CHECK(one.status == SimulationStatus::Diverged);
  check_close(one.summary, scalar);
}

TEST_CASE("invalid batch options and cases are input errors", "[analysis][batch]") {
  const Scenario s = testing::bantam(Mu1Sign::Convergent, 1.0);
  BatchSimulationOptions o = options_for(s);
  o.step = 0.0;
  CHECK_THROWS_AS(BatchSimulator(s, o), InputError);
  o = options_for(s);
  o.tail_fraction = 1.5;
  CHECK_THROWS_AS(BatchSimulator(s, o), InputError);
  o = options_for(s);
  o.divergence_bound = -1.0;
  CHECK_THROWS_AS(BatchSimulator(s, o), InputError);
  const BatchSimulator sim(s, options_for(s));
  SjaParameters wrong{Eigen::VectorXd::Ones(2), Eigen::VectorXd::Ones(2)};
  CHECK_THROWS_AS(sim.run(std::span(&wrong, 1)), InputError);
  CHECK(sim.run({}).cases.empty());
}
