#include <catch2/catch.hpp>

#include "analysis/simulation/monte_carlo.hpp"
#include "model/input_error.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

TEST_CASE("Monte Carlo results are identical for 1 and 2 threads", "[analysis][montecarlo]") {
  const Scenario s = testing::bantam();
  MonteCarloOptions o;
  o.simulation.horizon = 6.0;
  o.settings.cases = 6;
  o.settings.seed = 12345;
  o.threads = 1;
  const MonteCarloResult a = run_monte_carlo(s, o);
  o.threads = 2;
  const MonteCarloResult b = run_monte_carlo(s, o);
  REQUIRE(a.cases.size() == b.cases.size());
  for (std::size_t k = 0; k < a.cases.size(); ++k) {
    CHECK(a.cases[k].simulation.theta.theta1 == b.cases[k].simulation.theta.theta1);
    CHECK(a.cases[k].simulation.theta.theta2 == b.cases[k].simulation.theta.theta2);
    // Bit-identical, not merely close.
    CHECK(a.cases[k].simulation.summary.final_error == b.cases[k].simulation.summary.final_error);
    CHECK(a.cases[k].simulation.summary.rms_error == b.cases[k].simulation.summary.rms_error);
  }
  CHECK(a.converged == b.converged);
}

TEST_CASE("each case is replayable alone from (seed, index)", "[analysis][montecarlo]") {
  const Scenario s = testing::bantam();
  MonteCarloOptions o;
  o.simulation.horizon = 4.0;
  o.settings.cases = 5;
  o.settings.seed = 7;
  const MonteCarloResult r = run_monte_carlo(s, o);
  const SjaParameters theta = draw_case(s, scenario_deviation_box(s), 7, 3);
  CHECK(theta.theta1 == r.cases[3].simulation.theta.theta1);
  SimulationOptions so = testing::simulation_for(4.0);
  so.recording = SeriesRecording::Off;
  so.tail_fraction = o.settings.criterion.tail_fraction;
  CHECK(simulate(s, theta, so).summary.final_error == r.cases[3].simulation.summary.final_error);
}

TEST_CASE("draws are uniform within the deviation box", "[analysis][montecarlo]") {
  const Scenario s = testing::bantam();
  const DeviationBox box{RelativeBounds::symmetric(Eigen::VectorXd::Constant(s.m(), 0.2)),
                         RelativeBounds::symmetric(Eigen::VectorXd::Constant(s.m(), 0.1))};
  double sum = 0.0, sum_sq = 0.0;
  const int N = 4000;
  for (int k = 0; k < N; ++k) {
    const SjaParameters p = draw_case(s, box, 99, static_cast<std::uint64_t>(k));
    const Eigen::ArrayXd r1 = p.theta1.cwiseQuotient(s.theta_hat.theta1).array() - 1.0;
    const Eigen::ArrayXd r2 = p.theta2.cwiseQuotient(s.theta_hat.theta2).array() - 1.0;
    REQUIRE(r1.abs().maxCoeff() <= 0.2);
    REQUIRE(r2.abs().maxCoeff() <= 0.1);
    sum += r1(0);
    sum_sq += r1(0) * r1(0);
  }
  // U(−0.2, 0.2): mean 0, variance 0.4²/12; 4000 samples give a standard error of ~0.0018.
  CHECK(sum / N == Approx(0.0).margin(0.008));
  CHECK(sum_sq / N == Approx(0.16 / 12.0).epsilon(0.08));
  // Different seeds give different draws.
  CHECK(draw_case(s, box, 1, 0).theta1 != draw_case(s, box, 2, 0).theta1);
}

TEST_CASE("invalid Monte Carlo options are input errors", "[analysis][montecarlo]") {
  const Scenario s = testing::bantam();
  MonteCarloOptions o;
  o.settings.cases = 0;
  CHECK_THROWS_AS(run_monte_carlo(s, o), InputError);
  o.settings.cases = 2;
  const RelativeBounds wrong_size = RelativeBounds::symmetric(Eigen::VectorXd::Constant(2, 0.1));
  o.box = DeviationBox{wrong_size, wrong_size};
  CHECK_THROWS_AS(run_monte_carlo(s, o), InputError);
}

TEST_CASE("a study whose results cannot fit in memory is refused before it starts", "[analysis][montecarlo]") {
  const Scenario s = testing::bantam();
  MonteCarloOptions o;
  // 10^7 cases with a time series of 2002 samples of 31 doubles each: about 5 TB.
  o.settings.cases = 10'000'000;
  o.simulation.horizon = 20.0;
  o.simulation.record_interval = 0.01;
  o.recording = SeriesRecording::Record;
  CHECK_THROWS_WITH(o.validate(s), Catch::Contains("cases") && Catch::Contains("GiB") &&
                                       Catch::Contains("without the time series"));
  // A small study with its time series fits.
  o.settings.cases = 100;
  CHECK_NOTHROW(o.validate(s));
}

TEST_CASE("the work of a study is known before it runs", "[analysis][montecarlo]") {
  const Scenario s = load_preset("bantam");
  MonteCarloOptions o;
  o.settings.cases = 3;
  o.simulation.horizon = 2.0;
  o.simulation.step = 1e-3;
  o.simulation.record_interval = 0.05;
  o.recording = SeriesRecording::Off;
  CHECK(estimate_work(s, o).case_steps == 3.0 * 2000.0);
  CHECK(estimate_work(s, o).series_bytes == 0.0);
  // Recorded: the estimate bounds what the run keeps, and by little.
  o.recording = SeriesRecording::Record;
  const MonteCarloWork w = estimate_work(s, o);
  const MonteCarloResult r = run_monte_carlo(s, o);
  double bytes = 0.0, steps = 0.0;
  for (const MonteCarloCase& c : r.cases) {
    const TimeSeries& ts = c.simulation.series;
    bytes += 8.0 * static_cast<double>(ts.t.size() + ts.x.size() + ts.xm.size() + ts.e.size() + ts.u_d.size() +
                                       ts.u.size() + ts.v.size() + ts.f.size()) +
             static_cast<double>(ts.clipped.size());
    steps += static_cast<double>(c.simulation.summary.steps);
  }
  CHECK(steps == w.case_steps);
  CHECK(bytes > 0.0);
  CHECK(w.series_bytes >= bytes);
  CHECK(w.series_bytes <= 1.05 * bytes);
}
