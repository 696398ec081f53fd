#include <catch2/catch.hpp>

#include <cmath>
#include <numeric>
#include <vector>

#include "solvers/random_stream.hpp"
#include "solvers/residual_whiteness.hpp"

using namespace sjacert;

namespace {

Eigen::VectorXd white(RandomStream& rng, int n, double sigma) {
  Eigen::VectorXd r(n);
  for (int k = 0; k < n; ++k) r(k) = sigma * rng.standard_normal();
  return r;
}

}  // namespace

TEST_CASE("the lag-1 statistic of white noise is standard normal, also pooled over series of unequal scale",
          "[residual_whiteness]") {
  constexpr int kReplications = 2000;
  double sum = 0.0, sum2 = 0.0;
  int rejected = 0;
  for (int rep = 0; rep < kReplications; ++rep) {
    RandomStream rng(11, static_cast<std::uint64_t>(rep));
    // Three "states" of very different noise levels, as the states of a plant.
    const std::vector<Eigen::VectorXd> series{white(rng, 300, 1e-4), white(rng, 300, 1.0), white(rng, 300, 50.0)};
    const Lag1AutocorrelationTest t = lag1_autocorrelation_test(series);
    CHECK(t.pairs == 3 * 299);
    sum += t.z;
    sum2 += t.z * t.z;
    if (t.p_value < 0.05) ++rejected;
  }
  const double mean = sum / kReplications, variance = sum2 / kReplications - mean * mean;
  // Mean of N(0, 1) over 2000 draws: standard error 0.022; variance: standard error 0.032.
  CHECK(std::fabs(mean) < 0.1);
  CHECK(variance == Approx(1.0).margin(0.12));
  // Rejections at 5 %: binomial(2000, 0.05) has mean 100 and standard deviation 9.7.
  CHECK(rejected > 100 - 4 * 10);
  CHECK(rejected < 100 + 4 * 10);
}

TEST_CASE("the lag-1 statistic detects AR(1) residuals and estimates their correlation", "[residual_whiteness]") {
  RandomStream rng(3, 0);
  Eigen::VectorXd r(5000);
  r(0) = rng.standard_normal();
  for (Eigen::Index k = 1; k < r.size(); ++k) r(k) = 0.5 * r(k - 1) + rng.standard_normal();
  const Lag1AutocorrelationTest t = lag1_autocorrelation_test({r});
  CHECK(t.correlation == Approx(0.5).margin(0.04));  // 1/√5000 = 0.014 of spread
  CHECK(t.z > 20.0);
  CHECK(t.p_value < 1e-20);
  // Pairs never straddle two series: two constant series of opposite sign have no lag-1 product < 0.
  const Lag1AutocorrelationTest split = lag1_autocorrelation_test({Eigen::VectorXd::Ones(4), -Eigen::VectorXd::Ones(4)});
  CHECK(split.pairs == 6);
  CHECK(split.correlation == Approx(6.0 / 8.0));
  // Nothing to test: z = 0, p = 1.
  const Lag1AutocorrelationTest none = lag1_autocorrelation_test({Eigen::VectorXd::Zero(5)});
  CHECK(none.z == 0.0);
  CHECK(none.p_value == 1.0);
}

TEST_CASE("the critical z of the lag-1 test is the normal quantile", "[residual_whiteness]") {
  CHECK(lag1_critical_z(0.05) == Approx(1.959963985).epsilon(1e-9));
  CHECK(lag1_critical_z(1e-3) == Approx(3.290526731).epsilon(1e-9));
  CHECK(std::erfc(lag1_critical_z(0.2) / std::sqrt(2.0)) == Approx(0.2).epsilon(1e-12));
}

TEST_CASE("the runs test's p-value is the exact tail of the runs distribution", "[residual_whiteness]") {
  // Every arrangement of 4 positive and 3 negative signs, counted by runs: the p-value of each
  // observed count must be the share of arrangements with at most that many runs.
  const int a = 4, b = 3, N = a + b;
  std::vector<int> count(N + 2, 0);
  int total = 0;
  std::vector<std::vector<double>> examples(N + 2);
  for (int mask = 0; mask < (1 << N); ++mask) {
    if (__builtin_popcount(static_cast<unsigned>(mask)) != a) continue;
    std::vector<double> s;
    int runs = 0, previous = 0;
    for (int i = 0; i < N; ++i) {
      const int sign = (mask >> i) & 1 ? 1 : -1;
      s.push_back(sign * (1.0 + i));
      if (sign != previous) ++runs;
      previous = sign;
    }
    ++count[static_cast<std::size_t>(runs)];
    ++total;
    examples[static_cast<std::size_t>(runs)] = s;
  }
  REQUIRE(total == 35);  // C(7, 4)
  int cumulative = 0;
  for (int r = 2; r <= N; ++r) {
    cumulative += count[static_cast<std::size_t>(r)];
    if (examples[static_cast<std::size_t>(r)].empty()) continue;
    const RunsTest t = runs_test(examples[static_cast<std::size_t>(r)]);
    CHECK(t.runs == r);
    CHECK(t.positive == a);
    CHECK(t.negative == b);
    CHECK(t.p_value == Approx(static_cast<double>(cumulative) / total).epsilon(1e-12));
    CHECK(t.expected == Approx(1.0 + 2.0 * a * b / N));
  }
}

TEST_CASE("the runs test holds its level on independent signs and rejects a missed curvature", "[residual_whiteness]") {
  int rejected = 0;
  constexpr int kReplications = 2000;
  for (int rep = 0; rep < kReplications; ++rep) {
    RandomStream rng(5, static_cast<std::uint64_t>(rep));
    std::vector<double> r(40);
    for (double& x : r) x = rng.standard_normal();
    if (runs_test(r).p_value < 0.05) ++rejected;
  }
  // The distribution is discrete, so P(p < 0.05) ≤ 0.05: at most 100 of 2000, with 4 σ margin.
  CHECK(rejected < 100 + 4 * 10);
  CHECK(rejected > 0);
  // Residuals of a straight line fitted to a parabola: + at both ends, − in the middle.
  std::vector<double> curved;
  for (int i = 0; i < 40; ++i) {
    const double x = (i - 19.5) / 19.5;
    curved.push_back(x * x - 1.0 / 3.0);
  }
  const RunsTest t = runs_test(curved);
  CHECK(t.runs == 3);
  CHECK(t.p_value < 1e-6);
  // Zeros are left out; one sign only gives p = 1.
  CHECK(runs_test({0.0, 1.0, 0.0, 2.0}).p_value == 1.0);
}
