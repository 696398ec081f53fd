// The classical margins of the loop's linear part against a second method: the gain margins of
// every channel against the gains at which the closed loop's state matrix (with the gain on that
// channel) loses stability, found from its eigenvalues by bisection, over random scenarios (n = 1
// and m = n included); the phase and delay margins of a scalar loop against their closed forms;
// and the disk margins against what they promise (a disk's gain and phase range lies inside the
// loop's own margins).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "analysis/simulation/loop_margins.hpp"
#include "claims/random_scenarios.hpp"
#include "model/input_error.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;
using sjacert::testing::kClaimShapes;
using sjacert::testing::random_claim_scenario;

namespace {

bool stable_with(const Scenario& s, const Eigen::VectorXd& lambda, int j, double g) {
  Eigen::VectorXd gain = Eigen::VectorXd::Ones(s.m());
  gain(j) = g;
  return closed_loop_matrix(s, lambda, gain).eigenvalues().real().maxCoeff() < 0.0;
}

/// The first gain above 1 (or below 1) at which channel j's closed loop is unstable, scanning
/// factors of 1.02 up to `limit` and bisecting; +∞ (or 0) when none is found.
double first_unstable_gain(const Scenario& s, const Eigen::VectorXd& lambda, int j, bool up, double limit) {
  double good = 1.0;
  for (double g = up ? 1.02 : 1.0 / 1.02; up ? g <= limit : g >= 1.0 / limit; g = up ? g * 1.02 : g / 1.02) {
    if (stable_with(s, lambda, j, g)) {
      good = g;
      continue;
    }
    double bad = g;
    for (int it = 0; it < 80; ++it) {
      const double mid = std::sqrt(good * bad);
      (stable_with(s, lambda, j, mid) ? good : bad) = mid;
    }
    return std::sqrt(good * bad);
  }
  return up ? INFINITY : 0.0;
}

/// A loop with finite margins more often than the claims suite's well-damped scenarios give:
/// a Gaussian A (unstable and oscillatory modes among them), a Gaussian B, gains over decades.
Scenario rough_scenario(std::mt19937_64& gen) {
  std::normal_distribution<double> z(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 1 + static_cast<int>(u(gen) * 3), m = n + static_cast<int>(u(gen) * 3);
  Scenario s;
  s.A = Eigen::MatrixXd(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) s.A(i, j) = 2.0 * z(gen);
  s.B = Eigen::MatrixXd(n, m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) s.B(i, j) = z(gen);
  s.B_hat = s.B;
  s.gains.k_s = Eigen::VectorXd(n);
  for (int i = 0; i < n; ++i) s.gains.k_s(i) = std::pow(10.0, -1.0 + 2.5 * u(gen));
  s.gains.beta = Eigen::VectorXd::Zero(n);
  s.gains.gamma = std::pow(10.0, -1.0 + 2.0 * u(gen));
  return s;
}

}  // namespace

TEST_CASE("the gain margins are the gains at which the closed loop's eigenvalues cross the axis", "[margins]") {
  std::mt19937_64 gen(31);
  int compared = 0, finite = 0;
  for (int trial = 0; trial < 60; ++trial) {
    testing::ClaimScenarioOptions co;
    co.max_states = 3;
    const Scenario s = trial % 3 == 0 ? random_claim_scenario(gen, kClaimShapes[trial % std::size(kClaimShapes)], co)
                                      : rough_scenario(gen);
    INFO("trial " << trial << ", n = " << s.n() << ", m = " << s.m());
    const MarginPoint p = margins_at(s, Eigen::VectorXd::Ones(s.m()), LoopMarginsOptions{});
    const bool stable = closed_loop_matrix(s, Eigen::VectorXd::Ones(s.m()), Eigen::VectorXd::Ones(s.m()))
                            .eigenvalues().real().maxCoeff() < 0.0;
    REQUIRE(p.stable == stable);
    if (!stable) continue;
    for (int j = 0; j < s.m(); ++j) {
      INFO("channel " << j);
      const ChannelMargins& c = p.channels[static_cast<std::size_t>(j)];
      constexpr double kLimit = 1e3;
      const double up = first_unstable_gain(s, p.lambda, j, true, kLimit);
      const double down = first_unstable_gain(s, p.lambda, j, false, kLimit);
      if (std::isinf(up)) CHECK(c.gain_margin_upper > kLimit / 1.02);
      else {
        CHECK_THAT(c.gain_margin_upper, Catch::Matchers::WithinRel(up, 1e-6));
        ++finite;
      }
      if (down == 0.0) CHECK(c.gain_margin_lower < 1.02 / kLimit);
      else {
        CHECK_THAT(c.gain_margin_lower, Catch::Matchers::WithinRel(down, 1e-6));
        ++finite;
      }
      // The balanced disk: gains (2 − α)/(2 + α) .. (2 + α)/(2 − α) and phases ±2 atan(α/2)
      // lie inside the loop's own margins.
      const double a = c.disk_margin;
      if (a < 2.0) {
        CHECK((2.0 + a) / (2.0 - a) <= c.gain_margin_upper * (1.0 + 1e-9));
        CHECK((2.0 - a) / (2.0 + a) >= c.gain_margin_lower * (1.0 - 1e-9));
        CHECK(2.0 * std::atan(a / 2.0) * 180.0 / 3.14159265358979323846 <= c.phase_margin + 1e-6);
      }
      CHECK(p.disk_margin <= a * (1.0 + 1e-9));  // all channels at once: no more than one alone
      ++compared;
    }
  }
  CHECK(compared >= 20);
  CHECK(finite >= 10);  // the comparison is exercised, not only the infinite margins
}

TEST_CASE("a scalar loop's phase and delay margins have closed forms", "[margins]") {
  // x' = -a x + b u, K = 1/b: L(s) = lambda k (s + gamma) / (s (s + a)), k = k_s + 1.
  Scenario s;
  const double a = 2.0, b = 0.5, ks = 9.0, gamma = 1.5;
  s.A = Eigen::MatrixXd::Constant(1, 1, -a);
  s.B = Eigen::MatrixXd::Constant(1, 1, b);
  s.B_hat = s.B;
  s.gains.k_s = Eigen::VectorXd::Constant(1, ks);
  s.gains.beta = Eigen::VectorXd::Zero(1);
  s.gains.gamma = gamma;
  for (double lambda : {1.0, 0.7, 1.3}) {
    INFO("lambda " << lambda);
    const MarginPoint p = margins_at(s, Eigen::VectorXd::Constant(1, lambda), LoopMarginsOptions{});
    REQUIRE(p.stable);
    const double g = lambda * (ks + 1.0);
    const double w2 = 0.5 * ((g * g - a * a) + std::sqrt((g * g - a * a) * (g * g - a * a) + 4.0 * g * g * gamma * gamma));
    const double wc = std::sqrt(w2);
    const double pm = 90.0 + (std::atan(wc / gamma) - std::atan(wc / a)) * 180.0 / 3.14159265358979323846;
    const ChannelMargins& c = p.channels[0];
    CHECK_THAT(c.phase_crossover, Catch::Matchers::WithinRel(wc, 1e-9));
    CHECK_THAT(c.phase_margin, Catch::Matchers::WithinRel(pm, 1e-9));
    CHECK_THAT(c.delay_margin, Catch::Matchers::WithinRel(pm * 3.14159265358979323846 / 180.0 / wc, 1e-9));
    // The phase of L stays above −180°: no gain margin either way.
    CHECK(std::isinf(c.gain_margin_upper));
    CHECK(c.gain_margin_lower == 0.0);
  }
  LoopMarginsOptions bad;
  bad.frequencies = 3;
  CHECK_THROWS_AS(loop_margins(s, bad), InputError);
}

TEST_CASE("the margins do not depend on the thread count", "[margins]") {
  const Scenario s = testing::bantam();
  LoopMarginsOptions o;
  o.frequencies = 200;
  o.threads = 1;
  const LoopMarginsResult one = loop_margins(s, o);
  o.threads = 2;
  const LoopMarginsResult two = loop_margins(s, o);
  REQUIRE(one.points.size() == two.points.size());
  REQUIRE(one.points.size() == 65);  // θ̂ and the 2^6 corners
  CHECK(one.disk_margin == two.disk_margin);
  CHECK(one.delay_margin == two.delay_margin);
  CHECK(one.phase_margin == two.phase_margin);
  CHECK(one.gain_margin_lower == two.gain_margin_lower);
  CHECK(one.gain_margin_upper == two.gain_margin_upper);
  for (std::size_t k = 0; k < one.points.size(); ++k) {
    CHECK(one.points[k].name == two.points[k].name);
    CHECK(one.points[k].disk_margin == two.points[k].disk_margin);
  }
  o.threads = -1;
  CHECK_THROWS_AS(loop_margins(s, o), InputError);
}

TEST_CASE("the multivariable disk margin is no larger than the full grid scan of sigma_max(S - I/2) allows", "[margins]") {
  // Second method: every grid frequency's SVD (the margins skip the frequencies a norm bound
  // rules out), on the grid the margins use (file comment of loop_margins.hpp).  The refined
  // peak can only be higher than the grid's, so 1/disk margin is at least the grid maximum.
  std::mt19937_64 gen(20261224);
  LoopMarginsOptions o;
  o.frequencies = 300;
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Scenario s = rough_scenario(gen);
    const Eigen::VectorXd lambda = Eigen::VectorXd::Ones(s.m());
    const MarginPoint p = margins_at(s, lambda, o);
    if (!p.stable) continue;
    const Eigen::MatrixXd M = closed_loop_matrix(s, lambda, Eigen::VectorXd::Ones(s.m()));
    const double scale = std::max({1.0, s.gains.gamma, M.eigenvalues().cwiseAbs().maxCoeff(),
                                   s.A.eigenvalues().cwiseAbs().maxCoeff()});
    const double lo = 1e-5 * scale, hi = 1e3 * scale;
    const Eigen::Index m = s.m();
    double grid_max = 0.0;
    for (int k = 0; k < o.frequencies; ++k) {
      const double w = lo * std::pow(hi / lo, static_cast<double>(k) / (o.frequencies - 1));
      const Eigen::MatrixXcd L = loop_transfer(s, lambda, w);
      const Eigen::MatrixXcd S = (Eigen::MatrixXcd::Identity(m, m) + L).inverse();
      grid_max = std::max(grid_max, Eigen::JacobiSVD<Eigen::MatrixXcd>(S - 0.5 * Eigen::MatrixXcd::Identity(m, m))
                                        .singularValues()(0));
    }
    INFO("trial " << trial << " n = " << s.n() << " m = " << m);
    CHECK(1.0 / p.disk_margin >= grid_max * (1.0 - 1e-12));
    ++checked;
  }
  CHECK(checked >= 10);
}
