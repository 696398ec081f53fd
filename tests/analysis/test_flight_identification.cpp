#include <catch2/catch.hpp>

#include <cmath>

#include "analysis/flight_identification.hpp"
#include "analysis/simulation.hpp"
#include "model/allocation.hpp"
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

/// 10 s of flight recorded at every integration step (so that the linear interpolation of v
/// between samples is accurate).
SimulationResult fly(const Scenario& s) {
  SimulationOptions o = testing::simulation_for(10.0);
  o.settings.record_interval = o.settings.step;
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

}  // namespace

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
    // The residual model error is the linear interpolation of v within 1 ms steps.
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
  // Without measurement noise the residuals are model error alone: smooth, hence correlated.
  CHECK(r.residual_lag1_correlation > 0.5);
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
  o.level = 0.999;
  const double sigma = 1e-4;  // state units: far above the interpolation error of the model
  const IdentificationResult r = identify_flight(held, flight_log(sim, sigma, 7), o);
  REQUIRE(r.status == IdentificationStatus::Identified);
  CHECK(r.sigma == Approx(sigma).epsilon(0.02));
  // White noise dominates: the residuals' lag-1 autocorrelation is near 0 (its spread is 1/√N).
  CHECK(std::fabs(r.residual_lag1_correlation) < 0.05);
  for (const ArrayEstimate& a : r.arrays) {
    const double truth = s.theta_true.theta1(a.index - 1);
    INFO("array " << a.index << ": " << a.theta1.value << " ± " << a.theta1.std_error << ", true " << truth);
    CHECK(a.theta1.interval.contains(truth));
    CHECK(a.theta1.std_error < 1e-2 * truth);
    CHECK(a.theta2.status == ParameterStatus::Held);
  }
  REQUIRE(r.gust_scale);
  CHECK(r.gust_scale->interval.contains(1.0));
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
  CHECK_THROWS_WITH(identify_flight(s, log, o), Catch::Contains("--level"));
}
