// ζ_Nd1, ζ_Ṅd1 (24) against closed forms derived by hand for scalar reference models and for
// the gust alone.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <limits>
#include <utility>
#include <vector>

#include "analysis/certificate/zeta.hpp"
#include "model/scenario_io.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

namespace {

Eigen::MatrixXd mat1(double v) { return Eigen::MatrixXd::Constant(1, 1, v); }

/// ẋ = αx + …, reference ẋ_m = −a x_m + b δ, δ = sin t, no gust.
Scenario scalar_sine(double alpha, double a, double b, double xm0) {
  Scenario s;
  s.name = "scalar";
  s.A = mat1(alpha);
  s.B = s.B_hat = mat1(1.0);
  s.reference.A_m = mat1(-a);
  s.reference.B_m = Eigen::VectorXd::Constant(1, b);
  s.reference.input = ReferenceInput{ReferenceInput::Kind::Sine, 1.0, 1.0, 0.0, 0.0};
  s.gust.enabled = false;
  s.xm0 = Eigen::VectorXd::Constant(1, xm0);
  return s;
}

/// Closed form for scalar_sine (derived by hand):
///   x_m(t) = b/(a²+1)·(a sin t − cos t) + (x_m0 + b/(a²+1)) e^{−at}
///   N_d = α ẋ_m − ẍ_m,  Ṅ_d = α ẍ_m − x⃛_m.
struct ScalarClosedForm {
  double alpha, a, b, xm0;
  double c() const { return xm0 + b / (a * a + 1.0); }
  double k() const { return b / (a * a + 1.0); }
  double x1(double t) const { return k() * (a * std::cos(t) + std::sin(t)) - a * c() * std::exp(-a * t); }
  double x2(double t) const { return k() * (-a * std::sin(t) + std::cos(t)) + a * a * c() * std::exp(-a * t); }
  double x3(double t) const { return k() * (-a * std::cos(t) - std::sin(t)) - a * a * a * c() * std::exp(-a * t); }
  double N(double t) const { return alpha * x1(t) - x2(t); }
  double dN(double t) const { return alpha * x2(t) - x3(t); }
};

/// sup_{t ∈ [0, T]} |f| by a dense grid and golden-section refinement of the best cell.
template <class F>
double brute_sup(F f, double T, int points) {
  double best = 0.0, tb = 0.0;
  for (int k = 0; k <= points; ++k) {
    const double t = T * k / points, v = std::abs(f(t));
    if (v > best) best = v, tb = t;
  }
  double lo = std::max(0.0, tb - T / points), hi = std::min(T, tb + T / points);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 100; ++it) {
    const double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    if (std::abs(f(x1)) > std::abs(f(x2))) hi = x2;
    else lo = x1;
  }
  return std::max(best, std::abs(f(0.5 * (lo + hi))));
}

/// The bantam preset's samples arranged for ζ, with an evaluator of them.
struct BantamZeta {
  DisturbanceSamples samples = sample_disturbances(load_preset("bantam"));
  ZetaBlocks blocks{samples};
  ZetaEvaluator ev{blocks};
  /// Each sampled signal with the ζ of it in a report.
  std::array<std::pair<const Eigen::MatrixXd*, ZetaBound ZetaBounds::*>, 2> signals() const {
    return {{{&samples.Nd, &ZetaBounds::Nd1}, {&samples.Nd_dot, &ZetaBounds::Nd1_dot}}};
  }
};

/// G Gᵀ with G = I + spread·(standard normal entries, drawn column by column): symmetric
/// positive definite (almost surely), as an S⁻¹ is.
Eigen::Matrix3d random_spd(std::mt19937_64& gen, double spread) {
  std::normal_distribution<double> z(0.0, 1.0);
  const Eigen::Matrix3d G = Eigen::Matrix3d::Identity() + spread * Eigen::Matrix3d::NullaryExpr([&] { return z(gen); });
  return G * G.transpose();
}

}  // namespace

TEST_CASE("zeta of a pure sinusoidal steady state is the closed-form amplitude", "[analysis][zeta]") {
  // Steady state from x_m(0) = x_ss(0) = −b/(a²+1): |N_d| has amplitude |b|√(α²+1)/√(a²+1)
  // (and so has |Ṅ_d| since ω = 1).
  const double alpha = -0.7, a = 2.5, b = 1.3;
  const Scenario s = scalar_sine(alpha, a, b, -b / (a * a + 1.0));
  const DisturbanceSamples samples = sample_disturbances(s);
  REQUIRE(samples.status == DisturbanceStatus::Bounded);
  const double amplitude = std::abs(b) * std::sqrt(alpha * alpha + 1.0) / std::sqrt(a * a + 1.0);
  for (double s_value : {1.0, 0.37, 4.0}) {
    const ZetaBounds z = zeta_bounds(samples, mat1(1.0 / s_value));
    CHECK(z.Nd1.steady_state_amplitude == Approx(amplitude / s_value).epsilon(1e-12));
    CHECK(z.Nd1.value == Approx(amplitude / s_value).epsilon(1e-9));
    CHECK(z.Nd1_dot.value == Approx(amplitude / s_value).epsilon(1e-9));
    CHECK(z.Nd1.sampled <= z.Nd1.value);
  }
}

TEST_CASE("zeta with a transient matches the closed form sup over time", "[analysis][zeta]") {
  const ScalarClosedForm cf{-1.0, 2.0, 3.0, 0.0};
  const Scenario s = scalar_sine(cf.alpha, cf.a, cf.b, cf.xm0);
  const DisturbanceSamples samples = sample_disturbances(s);
  REQUIRE(samples.status == DisturbanceStatus::Bounded);
  // The samples lie on the exact solution.
  for (Eigen::Index k = 0; k < samples.samples(); k += 97) {
    CHECK(samples.Nd(0, k) == Approx(cf.N(samples.t(k))).margin(1e-12));
    CHECK(samples.Nd_dot(0, k) == Approx(cf.dN(samples.t(k))).margin(1e-12));
  }
  // The transient is gone long before 80 s (e^{−160}); the periodic part repeats inside [0, 80].
  const double sup_N = brute_sup([&](double t) { return cf.N(t); }, 80.0, 400000);
  const double sup_dN = brute_sup([&](double t) { return cf.dN(t); }, 80.0, 400000);
  const ZetaBounds z = zeta_bounds(samples, mat1(1.0));
  CHECK(z.Nd1.value == Approx(sup_N).epsilon(1e-6));
  CHECK(z.Nd1_dot.value == Approx(sup_dN).epsilon(1e-6));
  CHECK(z.Nd1.value >= sup_N * (1.0 - 1e-6));
  CHECK(samples.horizon > 0.0);
  CHECK(samples.tail_bound_Nd <= 1e-6 * sup_N);
}

TEST_CASE("zeta after a step includes the one-sided limit at the step", "[analysis][zeta]") {
  // x_m = x_ss(1 − e^{−a(t−t_s)}), x_ss = b h/a: N_d = x_ss a(α + a) e^{−a(t−t_s)} for t > t_s,
  // Ṅ_d = −a N_d; the sups are at t_s⁺.
  const double alpha = 0.4, a = 3.0, b = 2.0, h = 1.5, ts = 0.8;
  Scenario s = scalar_sine(alpha, a, b, 0.0);
  s.reference.input = ReferenceInput{ReferenceInput::Kind::Step, h, 1.0, 0.0, ts};
  const DisturbanceSamples samples = sample_disturbances(s);
  const ZetaBounds z = zeta_bounds(samples, mat1(1.0));
  const double sup_N = std::abs(b * h * (alpha + a));
  // The sup is a sample (t_s⁺); the proven bound lies above it by at most the interpolation
  // bound, which the grid keeps below its tolerance (1e-6 of max ‖N_d‖, here the sup itself).
  CHECK(z.Nd1.sampled == Approx(sup_N).epsilon(1e-12));
  CHECK(z.Nd1_dot.sampled == Approx(a * sup_N).epsilon(1e-12));
  CHECK(z.Nd1.value >= sup_N);
  CHECK(z.Nd1_dot.value >= a * sup_N);
  CHECK(z.Nd1.value <= sup_N * (1.0 + 1.01e-6));
  CHECK(z.Nd1_dot.value <= a * sup_N * (1.0 + 1.01e-6));
  CHECK(z.Nd1.lower <= sup_N);
  CHECK(z.Nd1.lower >= sup_N * (1.0 - 1e-11));
  CHECK(z.Nd1.attained_at == Approx(ts));
  CHECK(z.Nd1.steady_state_amplitude == 0.0);
}

TEST_CASE("zeta of the gust alone is the closed-form peak of its derivatives", "[analysis][zeta][gust]") {
  // Zero reference from x_m(0) = 0: N_d = g φ̇(t), Ṅ_d = g φ̈(t) with φ̇ ≤ (U/2V0)(πV0/H) and
  // φ̈ ≤ (U/2V0)(πV0/H)², the latter attained at onset and end.
  Scenario s;
  s.A = (Eigen::MatrixXd(2, 2) << -1.0, 0.3, 0.2, -2.0).finished();
  s.B = s.B_hat = Eigen::MatrixXd::Identity(2, 2);
  s.reference.A_m = (Eigen::MatrixXd(2, 2) << -3.0, 1.0, 0.0, -0.5).finished();
  s.reference.B_m = Eigen::VectorXd::Ones(2);
  s.reference.input.kind = ReferenceInput::Kind::Zero;
  s.xm0 = Eigen::VectorXd::Zero(2);
  s.gust = Gust{true, 7.0, 11.0, 20.0, 0.5, (Eigen::VectorXd(2) << 2.0, -1.5).finished()};
  const Eigen::MatrixXd S = (Eigen::MatrixXd(2, 2) << 2.0, 0.4, 0.4, 0.8).finished();
  const Eigen::MatrixXd S_inv = S.inverse();
  const double amp = s.gust.U_ds / (2.0 * s.gust.V0), w = std::numbers::pi * s.gust.V0 / s.gust.H;
  const double g = (S_inv * s.gust.direction).norm();

  const DisturbanceSamples samples = sample_disturbances(s);
  const ZetaBounds z = zeta_bounds(samples, S_inv);
  // Sampled maxima below (or at) the closed-form sups, the proven bounds above them, and both
  // within the grid's tolerance.
  const double sup_N = g * amp * w, sup_dN = g * amp * w * w;
  CHECK(z.Nd1.sampled <= sup_N * (1.0 + 1e-12));
  CHECK(z.Nd1.sampled >= sup_N * (1.0 - 1e-5));
  CHECK(z.Nd1.value >= sup_N);
  CHECK(z.Nd1.value <= sup_N * (1.0 + 1e-5));
  CHECK(z.Nd1_dot.sampled == Approx(sup_dN).epsilon(1e-12));
  CHECK(z.Nd1_dot.value >= sup_dN);
  CHECK(z.Nd1_dot.value <= sup_dN * (1.0 + 1e-5));
  CHECK(z.Nd1.lower <= sup_N);
  CHECK(z.Nd1_dot.lower <= sup_dN);
  CHECK(samples.horizon >= s.gust.onset + 2.0 * s.gust.H / s.gust.V0);

  DisturbanceSamplingOptions off;
  off.include_gust = false;
  const ZetaBounds z0 = zeta_bounds(sample_disturbances(s, off), S_inv);
  CHECK(z0.Nd1.value == 0.0);
  CHECK(z0.Nd1_dot.value == 0.0);
}

TEST_CASE("the value path and the full report give the same zeta", "[analysis][zeta]") {
  const ScalarClosedForm cf{-1.0, 2.0, 3.0, 0.5};
  Scenario s = scalar_sine(cf.alpha, cf.a, cf.b, cf.xm0);
  s.gust = Gust{true, 5.0, 10.0, 25.0, 1.0, Eigen::VectorXd::Constant(1, 3.0)};
  const ZetaBlocks blocks(sample_disturbances(s));
  ZetaEvaluator ev(blocks);
  for (double sv : {0.5, 1.0, 3.0}) {
    const ZetaBounds z = zeta_bounds(blocks, mat1(1.0 / sv));
    const ZetaEvaluator::Values v = ev(mat1(1.0 / sv));
    CHECK(v.zeta_Nd1 == z.Nd1.value);
    CHECK(v.zeta_Nd1_dot == z.Nd1_dot.value);
  }
}

TEST_CASE("an unstable reference model gives infinite zeta, not an exception", "[analysis][zeta]") {
  const Scenario s = scalar_sine(-1.0, -0.5, 1.0, 0.0);  // A_m = +0.5
  const DisturbanceSamples samples = sample_disturbances(s);
  CHECK(samples.status == DisturbanceStatus::ReferenceUnstable);
  const ZetaBounds z = zeta_bounds(samples, mat1(1.0));
  CHECK(std::isinf(z.Nd1.value));
  CHECK(std::isinf(beta_required(z.Nd1.value, z.Nd1_dot.value, 1.0, 1.0)));
}

TEST_CASE("the branch and bound over blocks finds the max over every sample", "[analysis][zeta]") {
  // Against a plain scan of every sample (scalar loops, nothing shared with the evaluator), for
  // random symmetric positive definite S⁻¹ on the bantam preset's samples.
  BantamZeta bantam;
  const DisturbanceSamples& samples = bantam.samples;
  ZetaEvaluator& ev = bantam.ev;
  std::mt19937_64 gen(9);
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::MatrixXd M = random_spd(gen, 0.4);
    for (const auto& [V, report] : bantam.signals()) {
      double best = 0.0, t_best = 0.0;
      for (Eigen::Index k = 0; k < V->cols(); ++k) {
        double sq = 0.0;
        for (int i = 0; i < 3; ++i) {
          double y = 0.0;
          for (int j = 0; j < 3; ++j) y += M(i, j) * (*V)(j, k);
          sq += y * y;
        }
        if (std::sqrt(sq) > best) best = std::sqrt(sq), t_best = samples.t(k);
      }
      const ZetaBound zb = ev.report(M).*report;
      INFO("trial " << trial);
      CHECK(zb.sampled == Approx(best).epsilon(1e-14));
      // The argmax: the same sample unless two samples tie within rounding.
      if (zb.attained_at != t_best) {
        Eigen::Index k = 0;
        while (samples.t(k) != zb.attained_at) ++k;
        CHECK((M * V->col(k)).norm() == Approx(best).epsilon(1e-14));
      }
    }
    // The value path prunes against the tail as well and gives the same numbers.
    const ZetaEvaluator::Values v = ev(M);
    const ZetaBounds full = ev.report(M);
    CHECK(v.zeta_Nd1 == full.Nd1.value);
    CHECK(v.zeta_Nd1_dot == full.Nd1_dot.value);
  }
}

TEST_CASE("beta_required_above: the full value wherever it exceeds the level, never more than it below",
          "[analysis][zeta]") {
  // Second method: the full report (every sample, no floor) and beta_required() of its values,
  // for random S⁻¹, ε, γ and levels on both sides of the value: n = 1 (scalar loop with a gust),
  // n = 3 (bantam), n = 6 (a generated loop).
  std::vector<Scenario> scenarios;
  {
    Scenario s = scalar_sine(-1.0, 2.0, 3.0, 0.5);
    s.gust = Gust{true, 5.0, 10.0, 25.0, 1.0, Eigen::VectorXd::Constant(1, 3.0)};
    scenarios.push_back(s);
  }
  scenarios.push_back(load_preset("bantam"));
  scenarios.push_back(testing::shaped_loop(6, 6));
  std::mt19937_64 gen(41);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> z(0.0, 1.0);
  int exact_above = 0, pruned = 0;
  for (const Scenario& s : scenarios) {
    const ZetaBlocks blocks(sample_disturbances(s));
    REQUIRE(blocks.status == DisturbanceStatus::Bounded);
    ZetaEvaluator ev(blocks);
    const auto n = static_cast<Eigen::Index>(s.n());
    for (int trial = 0; trial < 40; ++trial) {
      const double spread = 0.6 * u(gen);
      const Eigen::MatrixXd G = Eigen::MatrixXd::Identity(n, n) + spread * Eigen::MatrixXd::NullaryExpr(n, n, [&] { return z(gen); });
      const Eigen::MatrixXd M = std::pow(10.0, 2.0 * u(gen) - 1.0) * (G * G.transpose());
      const double epsilon = std::pow(10.0, -3.0 * u(gen)), gamma = std::pow(10.0, 2.0 * u(gen) - 1.0);
      const ZetaBounds full = ZetaEvaluator(blocks).report(M);
      const double beta = beta_required(full.Nd1.value, full.Nd1_dot.value, gamma, epsilon);
      REQUIRE(std::isfinite(beta));
      for (double f : {-1.0, 0.0, 0.3, 0.9, 0.999999, 1.0, 1.000001, 1.2, 3.0, 1e6}) {
        const double level = f < 0.0 ? -std::numeric_limits<double>::infinity() : f * beta;
        long visited = 0;
        bool exact = false;
        const double b = ev.beta_required_above(M, gamma, epsilon, level, visited, exact);
        INFO("n = " << n << ", trial " << trial << ", level " << f << " x beta");
        if (beta > level) {
          CHECK(b == beta);
          CHECK(exact);
          ++exact_above;
        } else {
          CHECK(b <= beta);
          if (exact) CHECK(b == beta);
          else ++pruned;
        }
        CHECK(visited <= blocks.samples());
      }
    }
  }
  CHECK(exact_above > 0);
  CHECK(pruned > 0);  // the levels above the value do prune
}

TEST_CASE("the n = 3 sample products give the bits of Eigen's fixed-size product and norm", "[analysis][zeta]") {
  // The evaluator's n = 3 loop spells out (M v).squaredNorm() in Eigen's order; the sampled max
  // must be exactly the max of Eigen's own values, for matrices over many decades.
  BantamZeta bantam;
  std::mt19937_64 gen(31);
  std::uniform_real_distribution<double> decade(-8.0, 8.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix3d G_Gt = random_spd(gen, 1.0);
    const Eigen::Matrix3d M3 = std::pow(10.0, decade(gen)) * G_Gt;
    const Eigen::MatrixXd M = M3;
    for (const auto& [V, report] : bantam.signals()) {
      double best = 0.0;
      for (Eigen::Index k = 0; k < V->cols(); ++k)
        best = std::max(best, (M3 * Eigen::Vector3d(V->col(k))).squaredNorm());
      INFO("trial " << trial);
      CHECK((bantam.ev.report(M).*report).sampled == std::sqrt(best));
    }
  }
}
