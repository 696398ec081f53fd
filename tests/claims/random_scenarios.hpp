#pragma once
/// Random scenarios for the claims suite (tests/claims/test_claims.cpp): n from 1 to 5 states,
/// m from n to 2n + 2 arrays, random B, A, reference model, gains and box, drawn from a fixed
/// seed, with the degenerate shapes of the certificate's algebra on purpose.

#include <random>
#include <stdexcept>

#include <Eigen/Dense>

#include "model/input_error.hpp"
#include "model/scenario.hpp"
#include "model/scenario_io.hpp"

namespace sjacert::testing {

enum class ClaimShape {
  Ordinary,        ///< B = [I + noise | random columns], B̂ = B
  OneState,        ///< n = 1 (no dominance margins: ε = 1)
  SquareArrays,    ///< m = n (K = B̂⁻¹, no null space)
  ZeroColumnBhat,  ///< one array absent from B̂ (its row of K is zero), present in the plant
  EqualArrays,     ///< two arrays with the same column of B
  PerturbedBhat,   ///< B̂ = B + noise: X ≠ I already at θ̂
};
inline constexpr ClaimShape kClaimShapes[] = {ClaimShape::Ordinary,       ClaimShape::OneState,
                                              ClaimShape::SquareArrays,   ClaimShape::ZeroColumnBhat,
                                              ClaimShape::EqualArrays,    ClaimShape::PerturbedBhat};

struct ClaimScenarioOptions {
  int max_states = 5;
  double min_deviation = 0.02, max_deviation = 0.4;  ///< the box's p
  bool gust = true;                                  ///< a quarter of the scenarios get a gust
};

/// One random scenario of the given shape (retried until it validates).
inline Scenario random_claim_scenario(std::mt19937_64& gen, ClaimShape shape, const ClaimScenarioOptions& o = {}) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> z(0.0, 1.0);
  auto uniform = [&](double a, double b) { return a + (b - a) * u(gen); };
  auto log_uniform = [&](double a, double b) { return std::exp(uniform(std::log(a), std::log(b))); };
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int n = shape == ClaimShape::OneState ? 1 : 1 + static_cast<int>(u(gen) * o.max_states);
    int m = n;
    if (shape != ClaimShape::SquareArrays) m = n + static_cast<int>(u(gen) * (n + 3));  // n .. 2n + 2
    if ((shape == ClaimShape::ZeroColumnBhat || shape == ClaimShape::EqualArrays) && m == n) m = n + 1;
    Scenario s;
    s.name = "claim";
    s.source = "claims suite";
    s.A = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) {
      s.A(i, i) = -uniform(0.5, 5.0);
      for (int j = 0; j < n; ++j)
        if (i != j) s.A(i, j) = 0.2 * z(gen);
    }
    s.B = Eigen::MatrixXd::Zero(n, m);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) s.B(i, j) = (j < n ? (i == j ? 1.0 : 0.0) + 0.3 * z(gen) : 0.5 * z(gen));
    if (shape == ClaimShape::EqualArrays) s.B.col(m - 1) = s.B.col(static_cast<Eigen::Index>(u(gen) * (m - 1)));
    s.B_hat = s.B;
    if (shape == ClaimShape::ZeroColumnBhat) s.B_hat.col(n + static_cast<Eigen::Index>(u(gen) * (m - n))).setZero();
    if (shape == ClaimShape::PerturbedBhat)
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < m; ++j) s.B_hat(i, j) += 0.08 * z(gen);
    s.theta_hat.theta1 = Eigen::VectorXd(m);
    s.theta_hat.theta2 = Eigen::VectorXd(m);
    for (int j = 0; j < m; ++j) {
      s.theta_hat.theta1(j) = uniform(10.0, 40.0);
      s.theta_hat.theta2(j) = uniform(8.0, 15.0);
    }
    s.theta_true = s.theta_hat;
    s.reference.A_m = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) {
      s.reference.A_m(i, i) = -uniform(1.0, 6.0);
      for (int j = i + 1; j < n; ++j) s.reference.A_m(i, j) = 0.3 * z(gen);
    }
    s.reference.B_m = Eigen::VectorXd(n);
    for (int i = 0; i < n; ++i) s.reference.B_m(i) = z(gen);
    s.reference.input = ReferenceInput{ReferenceInput::Kind::Sine, uniform(0.5, 2.0), uniform(0.3, 2.0), 0.0, 0.0};
    if (o.gust && u(gen) < 0.25) {
      Eigen::VectorXd g(n);
      for (int i = 0; i < n; ++i) g(i) = z(gen);
      s.gust = Gust{true, 5.0, 15.0, 25.0, 1.0, g};
    } else {
      s.gust = Gust{false, 0.0, 1.0, 1.0, 0.0, Eigen::VectorXd::Zero(n)};
    }
    s.gains.k_s = Eigen::VectorXd(n);
    s.gains.beta = Eigen::VectorXd(n);
    for (int i = 0; i < n; ++i) {
      s.gains.k_s(i) = log_uniform(0.1, 100.0);
      s.gains.beta(i) = log_uniform(0.01, 1000.0);
    }
    s.gains.gamma = uniform(0.2, 2.0);
    s.controller.epsilon_sat = 1.0;
    const double p = uniform(o.min_deviation, o.max_deviation);
    s.uncertainty.theta1 = RelativeBounds::symmetric(Eigen::VectorXd::Constant(m, p));
    s.uncertainty.theta2 = RelativeBounds::symmetric(Eigen::VectorXd::Constant(m, p));
    s.xm0 = Eigen::VectorXd::Zero(n);
    s.x0 = Eigen::VectorXd::Constant(n, 0.05);
    try {
      validate_scenario(s);
      return s;
    } catch (const InputError&) {
      // e.g. a B̂ whose random columns are rank-deficient: draw again
    }
  }
  throw std::runtime_error("random_claim_scenario: no valid scenario in 100 attempts");
}

}  // namespace sjacert::testing
