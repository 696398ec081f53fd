#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "analysis/identification/bench_data_generator.hpp"
#include "analysis/identification/bench_identification.hpp"
#include "model/enum_names.hpp"
#include "model/scenario_io.hpp"
#include "solvers/random_stream.hpp"

using namespace sjacert;

namespace {

/// [lo, hi] with P(X < lo) ≤ (1 − q)/2 and P(X > hi) ≤ (1 − q)/2 for X ~ Binomial(n, p):
/// the range a correct q-level test accepts.
std::pair<int, int> binomial_range(int n, double p, double q) {
  std::vector<double> pmf(std::size_t(n) + 1);
  for (int k = 0; k <= n; ++k)
    pmf[std::size_t(k)] = std::exp(std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) +
                                   k * std::log(p) + (n - k) * std::log1p(-p));
  const double tail = 0.5 * (1.0 - q);
  int lo = 0, hi = n;
  double below = 0.0, above = 0.0;
  while (below + pmf[std::size_t(lo)] <= tail) below += pmf[std::size_t(lo++)];
  while (above + pmf[std::size_t(hi)] <= tail) above += pmf[std::size_t(hi--)];
  return {lo, hi};
}

struct Coverage {
  int theta1 = 0, theta2 = 0, total = 0;
};

/// Intervals that contain the true θ, over `sets` seeded data sets.
Coverage coverage(const Scenario& s, BenchDataOptions data, const BenchIdentificationOptions& fit, int sets,
                  std::uint64_t first_seed = 1) {
  Coverage c;
  for (int k = 0; k < sets; ++k) {
    data.seed = first_seed + std::uint64_t(k);
    const IdentificationResult r = identify_bench(generate_bench_data(s, data), fit);
    for (const ArrayEstimate& a : r.arrays) {
      c.theta1 += a.theta1.interval.contains(s.theta_true.theta1(a.index - 1));
      c.theta2 += a.theta2.interval.contains(s.theta_true.theta2(a.index - 1));
      ++c.total;
    }
  }
  return c;
}

}  // namespace

TEST_CASE("binomial acceptance range of the coverage tests", "[bench_identification]") {
  // Symmetric case against the normal approximation n/2 ± 3.29 sqrt(n)/2 (q = 0.999).
  const auto [lo, hi] = binomial_range(10000, 0.5, 0.999);
  CHECK(lo == Approx(5000 - 3.29 * 50).margin(2));
  CHECK(hi == Approx(5000 + 3.29 * 50).margin(2));
}

TEST_CASE("noise-free bench data recover theta to solver tolerance", "[bench_identification]") {
  const Scenario s = load_preset("bantam");
  BenchDataOptions data;
  data.noise = 0.0;
  for (RobustLoss loss : {RobustLoss::None, RobustLoss::Huber, RobustLoss::Cauchy}) {
    BenchIdentificationOptions fit;
    fit.loss = loss;
    const IdentificationResult r = identify_bench(generate_bench_data(s, data), fit);
    REQUIRE(r.status == IdentificationStatus::Identified);
    for (const ArrayEstimate& a : r.arrays) {
      CHECK(a.theta1.value == Approx(s.theta_true.theta1(a.index - 1)).epsilon(1e-9));
      CHECK(a.theta2.value == Approx(s.theta_true.theta2(a.index - 1)).epsilon(1e-9));
      CHECK(a.outlier_lines.empty());
    }
  }
}

TEST_CASE("bench fit and its statistics equal the closed-form weighted least squares", "[bench_identification]") {
  const Scenario s = load_preset("bantam");
  BenchDataOptions data;
  data.seed = 5;
  BenchData d = generate_bench_data(s, data);
  RandomStream rng(99, 0);
  for (auto& samples : d.arrays)
    for (BenchSample& x : samples) x.weight = 0.5 + rng.uniform01();
  const IdentificationResult r = identify_bench(d, {});
  for (const ArrayEstimate& a : r.arrays) {
    const auto& samples = d.arrays[std::size_t(a.index - 1)];
    const auto N = Eigen::Index(samples.size());
    Eigen::MatrixXd X(N, 2);
    Eigen::VectorXd y(N), w(N);
    for (Eigen::Index i = 0; i < N; ++i) {
      X(i, 0) = -1.0 / samples[std::size_t(i)].v;
      X(i, 1) = 1.0;
      y(i) = samples[std::size_t(i)].u;
      w(i) = samples[std::size_t(i)].weight;
    }
    const Eigen::Matrix2d XtWX = X.transpose() * w.asDiagonal() * X;
    const Eigen::Vector2d theta = XtWX.ldlt().solve(X.transpose() * w.asDiagonal() * y);
    const Eigen::VectorXd res = y - X * theta;
    const double sigma2 = res.dot(w.asDiagonal() * res) / double(N - 2);
    const Eigen::Matrix2d C = sigma2 * XtWX.inverse();
    CHECK(a.theta1.value == Approx(theta(0)).epsilon(1e-10));
    CHECK(a.theta2.value == Approx(theta(1)).epsilon(1e-10));
    CHECK(a.theta1.std_error == Approx(std::sqrt(C(0, 0))).epsilon(1e-8));
    CHECK(a.theta2.std_error == Approx(std::sqrt(C(1, 1))).epsilon(1e-8));
    CHECK(a.correlation == Approx(C(0, 1) / std::sqrt(C(0, 0) * C(1, 1))).epsilon(1e-8));
    CHECK(a.theta1.interval.upper - a.theta1.value == Approx(a.t_quantile * a.theta1.std_error).epsilon(1e-12));
    CHECK(a.dof == N - 2);
  }
}

TEST_CASE("coverage: 95 % intervals cover the true theta at their level", "[bench_identification][coverage]") {
  // 200 data sets × 6 arrays: 1200 independent intervals per parameter.  The model is linear in
  // θ and the noise Gaussian, so the coverage is exactly 95 %; accept the 99.9 % binomial range.
  const Scenario s = load_preset("bantam");
  const Coverage c = coverage(s, {}, {}, 200);
  const auto [lo, hi] = binomial_range(c.total, 0.95, 0.999);
  INFO("theta1 " << c.theta1 << "/" << c.total << ", theta2 " << c.theta2 << "/" << c.total << ", accepted ["
                 << lo << ", " << hi << "]");
  CHECK(c.theta1 >= lo);
  CHECK(c.theta1 <= hi);
  CHECK(c.theta2 >= lo);
  CHECK(c.theta2 <= hi);
}

TEST_CASE("coverage of the robust fits on clean data (asymptotic intervals)", "[bench_identification][coverage]") {
  const Scenario s = load_preset("bantam");
  for (RobustLoss loss : {RobustLoss::Huber, RobustLoss::Cauchy}) {
    BenchIdentificationOptions fit;
    fit.loss = loss;
    BenchDataOptions data;
    data.points = 50;
    const Coverage c = coverage(s, data, fit, 100);
    const auto [lo, hi] = binomial_range(c.total, 0.95, 0.999);
    INFO(to_string(loss) << ": theta1 " << c.theta1 << "/" << c.total << ", theta2 " << c.theta2 << "/" << c.total
                         << ", accepted [" << lo << ", " << hi << "]");
    CHECK(c.theta1 >= lo);
    CHECK(c.theta1 <= hi);
    CHECK(c.theta2 >= lo);
    CHECK(c.theta2 <= hi);
  }
}

TEST_CASE("errors in variables: intervals cover theta when v is noisy", "[bench_identification][coverage]") {
  const Scenario s = load_preset("bantam");
  BenchDataOptions data;
  data.points = 50;
  data.noise = 0.05;
  data.voltage_noise = 0.05;
  BenchIdentificationOptions eiv;
  eiv.variance_ratio = 1.0;  // σ_v²/σ_u², as generated
  const Coverage c = coverage(s, data, eiv, 100);
  const auto [lo, hi] = binomial_range(c.total, 0.95, 0.999);
  const Coverage plain = coverage(s, data, {}, 100);
  INFO("errors in variables: theta1 " << c.theta1 << ", theta2 " << c.theta2 << " of " << c.total << " (accepted ["
                                      << lo << ", " << hi << "]); v taken as exact: theta1 " << plain.theta1
                                      << ", theta2 " << plain.theta2);
  CHECK(c.theta1 >= lo);
  CHECK(c.theta1 <= hi);
  CHECK(c.theta2 >= lo);
  CHECK(c.theta2 <= hi);
  CHECK(plain.theta1 < lo);
}

TEST_CASE("10 % gross outliers: the robust fit stays within its intervals, the plain fit does not",
          "[bench_identification][outliers]") {
  const Scenario s = load_preset("bantam");
  BenchDataOptions data;
  data.points = 200;
  data.noise = 0.05;
  data.outlier_fraction = 0.1;
  BenchIdentificationOptions cauchy, huber;
  cauchy.loss = RobustLoss::Cauchy;
  huber.loss = RobustLoss::Huber;
  const int sets = 20;
  const Coverage robust = coverage(s, data, cauchy, sets);
  const Coverage plain = coverage(s, data, {}, sets);
  const Coverage hub = coverage(s, data, huber, sets);
  const auto [lo, hi] = binomial_range(robust.total, 0.95, 0.999);
  INFO("cauchy: theta1 " << robust.theta1 << ", theta2 " << robust.theta2 << "; huber: theta1 " << hub.theta1
                         << ", theta2 " << hub.theta2 << "; plain: theta1 " << plain.theta1 << ", theta2 "
                         << plain.theta2 << " of " << robust.total << " (accepted [" << lo << ", " << hi << "])");
  CHECK(robust.theta1 >= lo);
  CHECK(robust.theta2 >= lo);
  CHECK(plain.theta2 < robust.total / 2);

  // Every sample given a gross error is down-weighted, and of the clean ones about the 1.7 %
  // that Cauchy's weight < 0.5 (|f| > a = 2.385 σ) flags at the Gaussian: at most 5 % here.
  data.seed = 3;
  const BenchData d = generate_bench_data(s, data);
  BenchDataOptions clean = data;
  clean.outlier_fraction = 0.0;
  const BenchData c = generate_bench_data(s, clean);
  const IdentificationResult r = identify_bench(d, cauchy);
  for (const ArrayEstimate& a : r.arrays) {
    std::vector<int> gross;
    for (std::size_t i = 0; i < d.arrays[std::size_t(a.index - 1)].size(); ++i)
      if (d.arrays[std::size_t(a.index - 1)][i].u != c.arrays[std::size_t(a.index - 1)][i].u) gross.push_back(int(i));
    CHECK(gross.size() == 20);
    const auto& flagged = a.outlier_samples;
    CHECK(std::includes(flagged.begin(), flagged.end(), gross.begin(), gross.end()));
    CHECK(flagged.size() - gross.size() <= std::size_t(0.05 * (data.points - 20)));
  }
}

TEST_CASE("an array measured at one voltage only determines theta2 - theta1/v", "[bench_identification]") {
  const Scenario s = load_preset("bantam");
  BenchData d = generate_bench_data(s, {});
  for (BenchSample& x : d.arrays[2]) {
    x.v = 4.0;
    x.u = s.theta_true.theta2(2) - s.theta_true.theta1(2) / 4.0 + 0.01 * x.u;
  }
  const IdentificationResult r = identify_bench(d, {});
  CHECK(r.status == IdentificationStatus::NotIdentifiable);
  CHECK(r.arrays[2].theta1.status == ParameterStatus::NotIdentifiable);
  CHECK(r.arrays[2].theta2.status == ParameterStatus::NotIdentifiable);
  CHECK(r.arrays[1].theta1.status == ParameterStatus::Estimated);
  REQUIRE(r.null_space.size() == 1);
  // Along the null direction θ2 − θ1/v does not change: δθ2 = δθ1/v (relative units converted back).
  const NullDirection& nd = r.null_space[0];
  const double d1 = nd.theta1(2) * r.arrays[2].theta1.value, d2 = nd.theta2(2) * r.arrays[2].theta2.value;
  CHECK(d2 == Approx(d1 / 4.0).epsilon(1e-6));
  CHECK_THAT(r.message, Catch::Contains("theta1[3]"));
}

TEST_CASE("robust sigma is 1.4826 MAD, and options name the bad one", "[bench_identification]") {
  CHECK(robust_sigma({1.0, 2.0, 3.0, 4.0, 100.0}) == Approx(1.4826 * 1.0));
  CHECK(robust_sigma({-1.0, 1.0}) == Approx(1.4826 * 1.0));
  const BenchData d = generate_bench_data(load_preset("bantam"), {});
  BenchIdentificationOptions o;
  o.level = 1.0;
  CHECK_THROWS_WITH(identify_bench(d, o), Catch::Contains("level = "));
}

TEST_CASE("bench data of another law are rejected by the runs of their residuals", "[bench_identification]") {
  const Scenario s = load_preset("bantam");
  BenchDataOptions data;
  data.points = 40;
  BenchData bench = generate_bench_data(s, data);
  // Array 2 follows (2) plus a ripple of 1 deg (ten times the noise), two periods over its
  // samples in the order of v: a curve u = θ2 − θ1/v cannot follow it, and the fit's residuals
  // keep one sign over ranges of v.
  std::vector<BenchSample>& a2 = bench.arrays[1];
  std::vector<std::size_t> order(a2.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return a2[a].v < a2[b].v; });
  for (std::size_t rank = 0; rank < order.size(); ++rank)
    a2[order[rank]].u += std::sin(4.0 * M_PI * (rank + 0.5) / static_cast<double>(order.size()));
  const IdentificationResult r = identify_bench(bench, {});
  CHECK(r.status == IdentificationStatus::ModelRejected);
  CHECK_THAT(r.message, Catch::Contains("array 2 ("));
  CHECK(r.arrays[1].residual_runs.p_value < BenchIdentificationOptions{}.runs_level);
  // No interval is offered, so no box can be formed from it.
  for (const ArrayEstimate& a : r.arrays) CHECK_FALSE(std::isfinite(a.theta1.interval.lower));
  // The robust losses do not hide it: the ripple is no outlier.
  BenchIdentificationOptions cauchy;
  cauchy.loss = RobustLoss::Cauchy;
  CHECK(identify_bench(bench, cauchy).status == IdentificationStatus::ModelRejected);
}

TEST_CASE("the runs test rejects data of the model itself at its level", "[bench_identification]") {
  const Scenario s = load_preset("bantam");
  int arrays = 0, rejected = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    BenchDataOptions data;
    data.seed = seed;
    const IdentificationResult r = identify_bench(generate_bench_data(s, data), {});
    for (const ArrayEstimate& a : r.arrays) {
      ++arrays;
      rejected += a.residual_runs.p_value < BenchIdentificationOptions{}.runs_level;
    }
  }
  // Binomial(1200, ≤ 1e-3): mean ≤ 1.2; more than 7 has probability below 1e-4.
  CHECK(arrays == 1200);
  CHECK(rejected <= 7);
}
