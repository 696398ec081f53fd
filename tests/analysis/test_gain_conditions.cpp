// The k_s condition (46): the identity Ñ2 = M z against the definitions (12), (23), (27)–(31),
// V̇ = −zᵀWz against (9), (30), (35), (37), W accepting wherever (46) accepts, and the scaling
// windows against direct evaluation.
#include <catch2/catch.hpp>

#include <random>

#include "analysis/certificate/gain_conditions.hpp"

using namespace sjacert;

namespace {

struct Case {
  Eigen::MatrixXd A, S, S_inv, T;
  Eigen::VectorXd k_s;
  double gamma = 1.0;
};

Case random_case(int n, std::mt19937_64& rng, double a_scale = 2.0, double t_scale = 0.5,
                 double ks_lo = 0.1, double ks_hi = 3.0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), g(0.1, 2.0), ks(ks_lo, ks_hi);
  Case c;
  c.A = a_scale * Eigen::MatrixXd::NullaryExpr(n, n, [&] { return u(rng); });
  const Eigen::MatrixXd R = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return u(rng); });
  c.S = R * R.transpose() + 0.5 * Eigen::MatrixXd::Identity(n, n);
  c.S_inv = c.S.inverse();
  c.T = Eigen::MatrixXd::Identity(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) c.T(i, j) = t_scale * u(rng);
  c.k_s = Eigen::VectorXd::NullaryExpr(n, [&] { return ks(rng); });
  c.gamma = g(rng);
  return c;
}

}  // namespace

TEST_CASE("N~2 = M z matches a direct evaluation of (12), (23), (27)-(31)", "[analysis][ks]") {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> nd;
  for (int n : {1, 2, 3, 5}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Case c = random_case(n, rng);
      const Eigen::VectorXd e = Eigen::VectorXd::NullaryExpr(n, [&] { return nd(rng); });
      const Eigen::VectorXd r = Eigen::VectorXd::NullaryExpr(n, [&] { return nd(rng); });
      // (9): ė = r − γe.  (12), linear plant, t-only disturbance: Ñ = Aė + γė + Se.
      const Eigen::VectorXd e_dot = r - c.gamma * e;
      const Eigen::VectorXd N_tilde = c.A * e_dot + c.gamma * e_dot + c.S * e;
      const Eigen::VectorXd N1 = c.S.llt().solve(N_tilde);  // (23)
      // (16): μ̇0 = −(k_s + I) r;  (28): Λ_i = −Σ_{j>i} T̄_ij (k_sj + 1) r_j.
      const Eigen::VectorXd mu0_dot = -((c.k_s.array() + 1.0) * r.array()).matrix();
      Eigen::VectorXd Lambda0 = Eigen::VectorXd::Zero(n);
      for (int i = 0; i + 1 < n; ++i)
        for (int j = i + 1; j < n; ++j) Lambda0(i) -= c.T(i, j) * (c.k_s(j) + 1.0) * r(j);
      // (27): T̄ μ̇0 = [Λ; 0].
      const Eigen::MatrixXd Tbar = c.T - Eigen::MatrixXd::Identity(n, n);
      CHECK((Tbar * mu0_dot - Lambda0).norm() <= 1e-12 * (1.0 + Lambda0.norm()));
      const Eigen::VectorXd N2 = N1 + Lambda0;  // (31)
      Eigen::VectorXd z(2 * n);
      z << e, r;
      const Eigen::MatrixXd M = ntilde2_matrix(c.A, c.gamma, c.k_s, c.S_inv, c.T);
      CHECK((M * z - N2).norm() <= 1e-10 * (1.0 + N2.norm()));
    }
  }
}

TEST_CASE("V' = -z^T W z along (9), (30), (35), (37) for any N_d1 and mu1'", "[analysis][ks]") {
  std::mt19937_64 rng(12);
  std::normal_distribution<double> nd;
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 1 + trial % 4;
    const Case c = random_case(n, rng);
    auto randn = [&] { return Eigen::VectorXd(Eigen::VectorXd::NullaryExpr(n, [&] { return nd(rng); })); };
    const Eigen::VectorXd e = randn(), r = randn(), Nd1 = randn(), mu1_dot = randn();
    Eigen::VectorXd z(2 * n);
    z << e, r;
    const Eigen::MatrixXd M = ntilde2_matrix(c.A, c.gamma, c.k_s, c.S_inv, c.T);
    const Eigen::VectorXd N2 = M * z;
    // V = ½eᵀe + ½rᵀS⁻¹r + P:  V̇ = eᵀė + rᵀ(S⁻¹ṙ) + Ṗ, with (30) for S⁻¹ṙ and Ṗ = −L, (35), (37).
    const Eigen::VectorXd e_dot = r - c.gamma * e;
    const Eigen::VectorXd Sinv_r_dot = N2 + Nd1 - ((c.k_s.array() + 1.0) * r.array()).matrix() - c.T * mu1_dot - e;
    const double P_dot = -r.dot(Nd1 - c.T * mu1_dot);
    const double V_dot = e.dot(e_dot) + r.dot(Sinv_r_dot) + P_dot;
    const Eigen::MatrixXd W = lyapunov_derivative_matrix(M, c.gamma, c.k_s);
    CHECK(V_dot == Approx(-z.dot(W * z)).epsilon(1e-10).margin(1e-10));
    CHECK((W - W.transpose()).norm() == 0.0);
  }
}

TEST_CASE("the W test accepts wherever the paper's test (46) accepts", "[analysis][ks]") {
  std::mt19937_64 rng(13);
  int paper_passes = 0, W_only = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 1 + trial % 4;
    // Small A, T near I, large k_s: a region where (46) does pass sometimes.
    const Case c = random_case(n, rng, 0.3, 0.05, 1.0, 20.0);
    KsConditionOptions fast;
    fast.compute_scalings = false;
    const KsConditionResult k = ks_condition(c.A, c.gamma, c.k_s, c.S_inv, c.T, fast);
    if (k.passed) {
      ++paper_passes;
      CHECK(k.W_passed);
      // Quantitatively: λ_min(W) ≥ λ0 − ρ2²/(4 λ_min(k_s)).
      CHECK(k.W_min_eig >= k.margin - 1e-12);
    } else if (k.W_passed) {
      ++W_only;
    }
  }
  CHECK(paper_passes >= 20);
  CHECK(W_only >= 1);  // strictly less conservative on some cases
}

TEST_CASE("the scaling windows are the exact sets of passing scalings", "[analysis][ks]") {
  std::mt19937_64 rng(14);
  int windows = 0, W_windows = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const int n = 2 + trial % 3;
    const Case c = random_case(n, rng, 0.5, 0.3, 0.5, 2.0);
    const KsConditionResult k = ks_condition(c.A, c.gamma, c.k_s, c.S_inv, c.T);
    KsConditionOptions at_only;
    at_only.compute_scalings = false;
    auto paper_at = [&](double s) {
      return ks_condition(c.A, c.gamma, Eigen::VectorXd(s * c.k_s), c.S_inv, c.T, at_only).passed;
    };
    auto W_at = [&](double s) {
      return ks_condition(c.A, c.gamma, Eigen::VectorXd(s * c.k_s), c.S_inv, c.T, at_only).W_passed;
    };
    INFO("trial " << trial << ": " << k.scaling.message << " | " << k.W_scaling.message);
    // (46): with T̄ ≠ 0 the window is bounded or empty.
    CHECK(k.scaling.status != ScalingStatus::Unbounded);
    if (k.scaling.status == ScalingStatus::Window) {
      ++windows;
      CHECK(paper_at(k.scaling.c_lower));
      CHECK_FALSE(paper_at(k.scaling.c_lower * (1.0 - 1e-6)));
      CHECK(paper_at(k.scaling.c_upper));
      CHECK_FALSE(paper_at(k.scaling.c_upper * (1.0 + 1e-6)));
      CHECK(paper_at(std::sqrt(k.scaling.c_lower * k.scaling.c_upper)));
    }
    // A coarse independent scan agrees with the reported sets.
    for (double s = 1e-3; s < 1e5; s *= 1.7) {
      const bool in_paper = k.scaling.status != ScalingStatus::None && s > k.scaling.c_lower && s < k.scaling.c_upper;
      CHECK(paper_at(s) == in_paper);
      const bool in_W = k.W_scaling.status != ScalingStatus::None && s > k.W_scaling.c_lower &&
                        (k.W_scaling.status == ScalingStatus::Unbounded || s < k.W_scaling.c_upper);
      CHECK(W_at(s) == in_W);
    }
    if (k.W_scaling.status != ScalingStatus::None && k.W_scaling.c_lower > 0.0) {
      ++W_windows;
      CHECK(W_at(k.W_scaling.c_lower));
      CHECK_FALSE(W_at(k.W_scaling.c_lower * (1.0 - 1e-6)));
    }
    CHECK(k.passed == (k.scaling.status != ScalingStatus::None && 1.0 > k.scaling.c_lower && 1.0 < k.scaling.c_upper));
  }
  CHECK(windows >= 3);    // the test exercised bounded windows of (46)
  CHECK(W_windows >= 3);  // and lower ends of the W window
}

TEST_CASE("with T = I the paper's window is unbounded above", "[analysis][ks]") {
  std::mt19937_64 rng(15);
  Case c = random_case(3, rng);
  c.T = Eigen::MatrixXd::Identity(3, 3);
  const KsConditionResult k = ks_condition(c.A, c.gamma, c.k_s, c.S_inv, c.T);
  REQUIRE(k.scaling.status == ScalingStatus::Unbounded);
  // ρ2 does not depend on k_s then: c_lower = ρ2²/(4 λ0 λ_min(k_s)).
  CHECK(k.scaling.c_lower == Approx(k.rho2 * k.rho2 / (4.0 * k.lambda0 * k.lambda_min_ks)).epsilon(1e-8));
}
