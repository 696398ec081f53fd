#include <catch2/catch.hpp>

#include <cmath>

#include "analysis/identification/flight_identification.hpp"
#include "analysis/simulation/simulation.hpp"
#include "model/allocation.hpp"
#include "model/input_error.hpp"
#include "solvers/ode.hpp"
#include "solvers/random_stream.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

namespace {

/// The bantam loop with true parameters off the estimates.
Scenario flight_scenario() {
  Scenario s = testing::bantam();
  const double d[] = {0.10, -0.08, 0.05, -0.12, 0.15, -0.05};
  for (int j = 0; j < s.m(); ++j) {
    s.theta_true.theta1(j) *= 1.0 + d[j];
    s.theta_true.theta2(j) *= 1.0 - 0.5 * d[j];
  }
  return s;
}

/// A flight of `horizon` s recorded every `record_interval` s (the step when 0).
SimulationResult fly(const Scenario& s, double horizon = 10.0, double record_interval = 0.0) {
  SimulationOptions o = testing::simulation_for(horizon);
  o.settings.record_interval = record_interval > 0.0 ? record_interval : o.settings.step;
  return simulate(s, s.theta_true, o);
}

/// The time series of a simulation as a flight log, with Gaussian noise of σ on x.
FlightLog flight_log(const SimulationResult& sim, double sigma, std::uint64_t seed) {
  FlightLog log;
  log.source = "simulated.csv";
  log.t = sim.series.t;
  log.x = sim.series.x;
  log.v = sim.series.v;
  RandomStream rng(seed, 0);
  for (Eigen::Index i = 0; i < log.x.size(); ++i) log.x.data()[i] += sigma * rng.standard_normal();
  return log;
}

/// ẋ = A x + B u(t), u linear on [0, dt] from u0 to u1, by RK4 with many steps: the
/// independent reference for the exact discretization.
Eigen::VectorXd integrate_linear_input(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::VectorXd& x0,
                                       const Eigen::VectorXd& u0, const Eigen::VectorXd& u1, double dt) {
  const int steps = 4000;
  const double h = dt / steps;
  auto f = [&](double t, const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return A * x + B * (u0 + (t / dt) * (u1 - u0));
  };
  Eigen::VectorXd x = x0;
  for (int k = 0; k < steps; ++k) {
    const double t = k * h;
    const Eigen::VectorXd k1 = f(t, x), k2 = f(t + h / 2, x + h / 2 * k1), k3 = f(t + h / 2, x + h / 2 * k2),
                          k4 = f(t + h, x + h * k3);
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

}  // namespace

TEST_CASE("the sampled plant is the exact solution for an input linear between samples", "[flight_identification]") {
  const Scenario s = testing::bantam();
  const Eigen::VectorXd x0 = (Eigen::VectorXd(3) << 0.1, -0.2, 0.05).finished();
  Eigen::VectorXd u0(6), u1(6);
  u0 << 1.0, -2.0, 0.5, 3.0, -1.0, 2.0;
  u1 << -1.5, 0.5, 2.0, 1.0, 0.0, -3.0;
  for (double dt : {1e-3, 1e-2, 0.1}) {
    const SampledPlant p = sampled_plant(s.A, s.B, dt);
    const Eigen::VectorXd exact = integrate_linear_input(s.A, s.B, x0, u0, u1, dt);
    const Eigen::VectorXd x1 = p.Phi * x0 + p.Gamma0 * u0 + p.Gamma1 * (u1 - u0);
    INFO("dt = " << dt);
    CHECK((x1 - exact).norm() <= 1e-12 * (1.0 + exact.norm()));
  }
}

TEST_CASE("a simulated flight log recovers theta1 and B theta2, and says theta2 is not identifiable",
          "[flight_identification]") {
  const Scenario s = flight_scenario();
  const SimulationResult sim = fly(s);
  REQUIRE(sim.status == SimulationStatus::Completed);
  const IdentificationResult r = identify_flight(s, flight_log(sim, 0.0, 1));
  CHECK(r.solver.termination == LeastSquaresTermination::Converged);
  CHECK(r.status == IdentificationStatus::NotIdentifiable);
  const int m = s.m(), n = s.n();
  Eigen::VectorXd theta2_hat(m);
  for (const ArrayEstimate& a : r.arrays) {
    const int j = a.index - 1;
    // The only model error is the hold of v within 1 ms steps.
    CHECK(a.theta1.status == ParameterStatus::Estimated);
    CHECK(a.theta1.value == Approx(s.theta_true.theta1(j)).epsilon(1e-3));
    CHECK(a.theta2.status == ParameterStatus::NotIdentifiable);
    theta2_hat(j) = a.theta2.value;
  }
  // θ2 enters only through B θ2: that combination is recovered ...
  const Eigen::VectorXd b_true = s.B * s.theta_true.theta2, b_hat = s.B * theta2_hat;
  CHECK((b_hat - b_true).norm() <= 1e-3 * b_true.norm());
  // ... and the null space is exactly null(B), of dimension m − rank B, with nothing of θ1.
  const Eigen::Index rank_B = Eigen::FullPivLU<Eigen::MatrixXd>(s.B).rank();
  REQUIRE(Eigen::Index(r.null_space.size()) == m - rank_B);
  for (const NullDirection& d : r.null_space) {
    CHECK(d.theta1.norm() < 1e-6);
    const Eigen::VectorXd delta = d.theta2.cwiseProduct(theta2_hat);  // back to absolute units
    CHECK((s.B * delta).norm() <= 1e-6 * s.B.norm() * delta.norm());
  }
  CHECK_THAT(r.message, Catch::Contains("theta2[1]"));
  CHECK_THAT(r.message, !Catch::Contains("theta1"));
  CHECK(r.x_model.rows() == r.x_measured.rows());
  CHECK(r.x_model.cols() == n);
}

TEST_CASE("with theta2 held the flight log identifies theta1, and the intervals hold under noise",
          "[flight_identification]") {
  const Scenario s = flight_scenario();
  const SimulationResult sim = fly(s);
  Scenario held = s;
  held.theta_hat.theta2 = s.theta_true.theta2;  // e.g. from a bench identification
  FlightIdentificationOptions o;
  o.theta2 = FitChoice::Hold;
  o.gust_scale = FitChoice::Fit;
  const double sigma = 1e-4;  // state units: far above the hold error of the model
  const FlightLog log = flight_log(sim, sigma, 7);
  const IdentificationResult r = identify_flight(held, log, o);
  REQUIRE(r.status == IdentificationStatus::Identified);
  // White noise ε on x gives one-step residuals ε_{k+1} − Φ ε_k: E‖f‖² = (K − 1) σ² (n + ‖Φ‖²_F)
  // for the one interval length of the log (its projection on the 7 parameters is negligible).
  const SampledPlant p = sampled_plant(s.A, s.B, log.t(1) - log.t(0));
  const double expected_rms = sigma * std::sqrt((s.n() + p.Phi.squaredNorm()) / s.n());
  CHECK(r.rms_residual == Approx(expected_rms).epsilon(0.03));
  for (const ArrayEstimate& a : r.arrays) {
    const double truth = s.theta_true.theta1(a.index - 1);
    INFO("array " << a.index << ": " << a.theta1.value << " ± " << a.theta1.std_error << ", true " << truth);
    CHECK(a.theta1.interval.contains(truth));
    CHECK(a.theta1.std_error < 1e-2 * truth);
    // The allowance for model error bounds the noise too: it is never below the statistical half-width.
    CHECK(a.theta1.model_error >= r.t_quantile * a.theta1.std_error);
    CHECK(a.theta2.status == ParameterStatus::Held);
  }
  REQUIRE(r.gust_scale);
  CHECK(r.gust_scale->interval.contains(1.0));
}

TEST_CASE("on the tool's own logs the intervals cover the truth, or no interval is given",
          "[flight_identification]") {
  // Both presets; the true θ at the estimates and 10 % off them (θ2 held at its true value);
  // the log recorded at every step (the finest record), at the default interval and coarsely.
  int identified = 0, refused = 0;
  for (const char* preset : {"bantam", "bantam-b33"})
    for (bool off : {false, true})
      for (double record : {1e-3, 1e-2, 0.1}) {
        Scenario s = load_preset(preset);
        if (off) {
          const double d[] = {0.10, -0.08, 0.05, -0.12, 0.15, -0.05};
          for (int j = 0; j < s.m(); ++j) {
            s.theta_true.theta1(j) *= 1.0 + d[j];
            s.theta_true.theta2(j) *= 1.0 - 0.5 * d[j];
          }
          s.theta_hat.theta2 = s.theta_true.theta2;
        }
        const SimulationResult sim = fly(s, 20.0, record);
        REQUIRE(sim.status == SimulationStatus::Completed);
        FlightIdentificationOptions o;
        o.theta2 = FitChoice::Hold;
        o.max_step = 1e-3;  // the preset's simulation.step
        const IdentificationResult r = identify_flight(s, flight_log(sim, 0.0, 1), o);
        INFO(preset << (off ? ", theta off" : "") << ", record " << record << ": " << r.message);
        if (r.status != IdentificationStatus::Identified) {
          ++refused;
          for (const ArrayEstimate& a : r.arrays) CHECK_FALSE(std::isfinite(a.theta1.interval.lower));
          continue;
        }
        ++identified;
        for (const ArrayEstimate& a : r.arrays) {
          const double truth = s.theta_true.theta1(a.index - 1);
          INFO("array " << a.index << ": " << a.theta1.interval.lower << " .. " << a.theta1.interval.upper
                        << ", true " << truth);
          CHECK(a.theta1.interval.contains(truth));
          // The former intervals (t·se alone) missed the truth by many standard errors; the
          // interval now rests on the model-error allowance.
          CHECK(a.theta1.model_error > r.t_quantile * a.theta1.std_error);
        }
      }
  // Not vacuous: the fine and default records are identified.
  CHECK(identified >= 8);
  CHECK(identified + refused == 12);
}

TEST_CASE("a log of another aircraft is rejected by its residuals", "[flight_identification]") {
  // Logged with B(3,3) = -0.0535 (bantam-b33), identified with the printed -0.535 (bantam).
  const Scenario logged = load_preset("bantam-b33");
  const SimulationResult sim = fly(logged, 20.0, 1e-2);
  FlightIdentificationOptions o;
  o.theta2 = FitChoice::Hold;
  const IdentificationResult r = identify_flight(load_preset("bantam"), flight_log(sim, 0.0, 1), o);
  CHECK(r.status == IdentificationStatus::ModelRejected);
  CHECK(r.residual_lag1_correlation > o.max_residual_persistence);
  CHECK_THAT(r.message, Catch::Contains("the residuals reject the model"));
  for (const ArrayEstimate& a : r.arrays) CHECK_FALSE(std::isfinite(a.theta1.interval.lower));
}

TEST_CASE("a log that leaves an array unexcited reports that array's theta1 as not identifiable",
          "[flight_identification]") {
  Scenario s = flight_scenario();
  // Array 3 gets no command: u_d,3 = 0, so v_3 stays at θ̂1/θ̂2 for the whole flight.
  Eigen::MatrixXd K = allocation_matrix(s);
  K.row(2).setZero();
  s.controller.allocation = K;
  const SimulationResult sim = fly(s);
  REQUIRE(sim.status == SimulationStatus::Completed);
  const FlightLog log = flight_log(sim, 0.0, 1);
  REQUIRE(log.v.col(2).maxCoeff() == log.v.col(2).minCoeff());
  const IdentificationResult r = identify_flight(s, log);
  CHECK(r.status == IdentificationStatus::NotIdentifiable);
  CHECK(r.arrays[2].theta1.status == ParameterStatus::NotIdentifiable);
  for (int j : {0, 1, 3, 4, 5}) CHECK(r.arrays[std::size_t(j)].theta1.status == ParameterStatus::Estimated);
  CHECK_THAT(r.message, Catch::Contains("theta1[3]"));
  double theta1_3 = 0.0;
  for (const NullDirection& d : r.null_space) theta1_3 = std::max(theta1_3, std::fabs(d.theta1(2)));
  CHECK(theta1_3 > 0.1);
}

TEST_CASE("too short a log cannot bound its model error", "[flight_identification]") {
  const Scenario s = testing::bantam();
  const SimulationResult sim = fly(s, 20.0, 0.5);  // 41 samples: 120 residuals for 6 parameters
  FlightIdentificationOptions o;
  o.theta2 = FitChoice::Hold;
  const IdentificationResult r = identify_flight(s, flight_log(sim, 0.0, 1), o);
  CHECK(r.status != IdentificationStatus::Identified);
  for (const ArrayEstimate& a : r.arrays) CHECK_FALSE(std::isfinite(a.theta1.interval.lower));
}

TEST_CASE("flight options and logs that do not fit are input errors", "[flight_identification]") {
  const Scenario s = testing::bantam();
  FlightLog log;
  log.source = "f.csv";
  log.t = Eigen::VectorXd::LinSpaced(3, 0.0, 0.02);
  log.x = Eigen::MatrixXd::Zero(3, 2);
  log.v = Eigen::MatrixXd::Ones(3, s.m());
  CHECK_THROWS_WITH(identify_flight(s, log), Catch::Contains("f.csv: has 2 states and 6 arrays"));
  FlightIdentificationOptions o;
  o.level = 0.0;
  log.x = Eigen::MatrixXd::Zero(3, s.n());
  CHECK_THROWS_WITH(identify_flight(s, log, o), Catch::Contains("level = "));
}

TEST_CASE("samples far apart are refused before any work, naming the line", "[flight_identification]") {
  const Scenario s = testing::bantam();
  FlightLog log;
  log.source = "gap.csv";
  log.t = (Eigen::VectorXd(4) << 0.0, 0.01, 1e9, 1e9 + 0.01).finished();
  log.x = Eigen::MatrixXd::Constant(4, s.n(), 0.1);
  log.v = Eigen::MatrixXd::Constant(4, s.m(), 2.0);
  log.lines = {2, 3, 4, 5};
  FlightIdentificationOptions o;
  o.max_step = 1e-3;
  CHECK_THROWS_WITH(identify_flight(s, log, o),
                    Catch::Contains("gap.csv:4: the log needs") && Catch::Contains("more than simulation.max_steps") &&
                        Catch::Contains("1e+09 s from the previous sample"));
  // Within the budget the same gap over an unstable plant leaves double range: named too.
  o.max_steps = std::numeric_limits<std::int64_t>::max();
  o.max_step = 0.0;
  o.step_factor = 1e12;
  CHECK_THROWS_WITH(identify_flight(s, log, o), Catch::Contains("gap.csv:4: over the 1e+09 s from the previous sample"));
}
