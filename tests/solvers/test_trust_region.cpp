// The trust-region maximum on a sphere against closed forms: the one-dimensional case, an easy
// case built from its maximiser, the hard case, g = 0; and against a scan of the circle.
#include <cmath>
#include <limits>
#include <numbers>
#include <tuple>

#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include "solvers/trust_region.hpp"

using namespace sjacert;

namespace {

/// A rotation of the plane, so that H is not diagonal in the coordinates of the test.
Eigen::Matrix2d rotation(double angle) {
  Eigen::Matrix2d V;
  V << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  return V;
}

double quadratic(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::VectorXd& e) {
  return 0.5 * e.dot(H * e) + g.dot(e);
}

}  // namespace

TEST_CASE("one dimension: the max over e = ±R is ½λR² + |g|R", "[trust_region]") {
  for (const double lambda : {-2.0, 0.0, 3.5})
    for (const double g : {-1.25, 0.4})
      for (const double R : {0.1, 1.0, 7.0}) {
        const auto r = trust_region_max(Eigen::VectorXd::Constant(1, lambda), Eigen::MatrixXd::Identity(1, 1),
                                        Eigen::VectorXd::Constant(1, g), R, TrustRegionOutput::ValueAndPoint);
        const double expected = 0.5 * lambda * R * R + std::abs(g) * R;
        CHECK(r.value == Approx(expected).epsilon(1e-12));
        CHECK(r.value >= expected - 1e-15 * std::abs(expected));  // an upper bound
        REQUIRE(r.point.size() == 1);
        CHECK(r.point(0) == Approx(g > 0 ? R : -R).epsilon(1e-12));
      }
}

TEST_CASE("the easy case: the maximiser e = (μI − H)⁻¹g on the sphere and its value", "[trust_region]") {
  // In the eigenbasis: λ = (−1, 2), μ = 3 > λ_max and ê = (0.6, 0.8) on the unit sphere give
  // ĝ = (μ − λ)ê = (2.4, 0.8) and the max ½ Σ λ_i ê_i² + ĝᵀê = ½(−0.36 + 1.28) + 1.44 + 0.64 = 2.54.
  const Eigen::Vector2d lambda(-1.0, 2.0), e_hat(0.6, 0.8), g_hat(2.4, 0.8);
  for (const double angle : {0.0, 0.7, -2.1}) {
    const Eigen::Matrix2d V = rotation(angle);
    const Eigen::Vector2d g = V * g_hat;
    const auto r = trust_region_max(lambda, V, g, 1.0, TrustRegionOutput::ValueAndPoint);
    CHECK(r.value == Approx(2.54).epsilon(1e-12));
    REQUIRE(r.point.size() == 2);
    CHECK((r.point - V * e_hat).norm() < 1e-10);
    // Scaled: R = 2 and ĝ = (μ − λ)·2ê keep μ = 3; the max is ½ Σ λ_i (2ê_i)² + ĝᵀ(2ê) = 4·2.54.
    const auto s = trust_region_max(lambda, V, 2.0 * g, 2.0, TrustRegionOutput::ValueAndPoint);
    CHECK(s.value == Approx(4.0 * 2.54).epsilon(1e-12));
    CHECK((s.point - 2.0 * V * e_hat).norm() < 1e-10);
  }
}

TEST_CASE("the hard case: ĝ ⟂ the top eigenvector, the max is ½λ_max R² + ½ĝ₁²/(λ_max − λ₁)", "[trust_region]") {
  // λ = (−1, 2), ĝ = (0.5, 0), R = 1: |ĝ₁|/(λ₂ − λ₁) = 1/6 < R, so μ = λ_max and the maximiser is
  // (1/6, ±√(35/36)); its value ½λ₂R² + ½ĝ₁²/(λ₂ − λ₁) = 1 + 1/24.
  const Eigen::Vector2d lambda(-1.0, 2.0), g_hat(0.5, 0.0);
  for (const double angle : {0.0, 1.1}) {
    const Eigen::Matrix2d V = rotation(angle);
    const auto r = trust_region_max(lambda, V, V * g_hat, 1.0, TrustRegionOutput::ValueAndPoint);
    const double expected = 1.0 + 1.0 / 24.0;
    CHECK(r.value >= expected);  // an upper bound, within the documented 10⁻¹³
    CHECK(r.value - expected < 1e-12);
    // The point is on the sphere and no better than the max.
    REQUIRE(r.point.size() == 2);
    CHECK(r.point.norm() == Approx(1.0).epsilon(1e-14));
    const Eigen::Matrix2d H = V * lambda.asDiagonal() * V.transpose();
    CHECK(quadratic(H, V * g_hat, r.point) <= r.value);
  }
}

TEST_CASE("g = 0 or R = 0: ½λ_max R² exactly, along the top eigenvector", "[trust_region]") {
  const Eigen::Vector3d lambda(-3.0, 0.5, 4.0);
  const Eigen::Matrix3d V = Eigen::Matrix3d::Identity();
  const auto r = trust_region_max(lambda, V, Eigen::Vector3d::Zero(), 1.5, TrustRegionOutput::ValueAndPoint);
  CHECK(r.value == 0.5 * 4.0 * 1.5 * 1.5);
  CHECK(r.point.isApprox(Eigen::Vector3d(0.0, 0.0, 1.5)));
  CHECK(trust_region_max(lambda, V, Eigen::Vector3d(1.0, 2.0, 3.0), 0.0).value == 0.0);
  CHECK(trust_region_max(lambda, V, Eigen::Vector3d(1.0, 2.0, 3.0), 0.0).point.size() == 0);  // not asked for
}

TEST_CASE("against a scan of the circle: an upper bound, attained within the scan's resolution", "[trust_region]") {
  // Second method: the max of ½eᵀHe + gᵀe over 200 000 points of the circle ‖e‖ = R.
  const int steps = 200000;
  for (const auto& [h11, h12, h22, g1, g2, R] :
       {std::tuple{1.0, 0.3, -2.0, 0.2, -0.7, 1.3}, std::tuple{-4.0, 1.0, -1.0, 3.0, 0.1, 0.5},
        std::tuple{2.0, 0.0, 2.0, 0.0, 1e-9, 2.0}, std::tuple{0.5, -1.5, 0.2, -5.0, 4.0, 3.0}}) {
    Eigen::Matrix2d H;
    H << h11, h12, h12, h22;
    const Eigen::Vector2d g(g1, g2);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(H);
    const auto r = trust_region_max(eig.eigenvalues(), eig.eigenvectors(), g, R, TrustRegionOutput::ValueAndPoint);
    double scanned = -std::numeric_limits<double>::infinity();
    for (int k = 0; k < steps; ++k) {
      const double a = 2.0 * std::numbers::pi * k / steps;
      scanned = std::max(scanned, quadratic(H, g, Eigen::Vector2d(R * std::cos(a), R * std::sin(a))));
    }
    const double scale = H.norm() * R * R + g.norm() * R;
    INFO("H = [" << h11 << " " << h12 << "; " << h12 << " " << h22 << "], g = (" << g1 << ", " << g2 << "), R = " << R);
    CHECK(r.value >= scanned - 1e-14 * scale);
    CHECK(r.value - scanned < 1e-8 * scale);  // the scan misses the max by O((πR/steps)²)
    CHECK(quadratic(H, g, r.point) <= r.value + 1e-14 * scale);
  }
}
