#include <catch2/catch.hpp>

#include <cmath>

#include "model/open_loop_plant.hpp"
#include "solvers/identification_residuals.hpp"

using namespace sjacert;

namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Compares the automatic Jacobians of `f` at `blocks` with central differences.
void check_jacobians(const ResidualFunction& f, std::vector<std::vector<double>> blocks, double tolerance) {
  const int R = f.residual_count();
  const auto& sizes = f.parameter_block_sizes();
  REQUIRE(sizes.size() == blocks.size());
  std::vector<RowMajor> J;
  std::vector<double*> Jp;
  std::vector<const double*> p;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    J.emplace_back(R, sizes[b]);
    p.push_back(blocks[b].data());
  }
  for (auto& M : J) Jp.push_back(M.data());
  Eigen::VectorXd r0(R);
  REQUIRE(f.evaluate(p.data(), r0.data(), Jp.data()));
  for (std::size_t b = 0; b < blocks.size(); ++b)
    for (int k = 0; k < sizes[b]; ++k) {
      double& x = blocks[b][std::size_t(k)];
      const double x0 = x, h = 1e-6 * (1.0 + std::fabs(x0));
      Eigen::VectorXd rp(R), rm(R);
      x = x0 + h;
      f.evaluate(p.data(), rp.data(), nullptr);
      x = x0 - h;
      f.evaluate(p.data(), rm.data(), nullptr);
      x = x0;
      const Eigen::VectorXd fd = (rp - rm) / (2 * h);
      CHECK((J[b].col(k) - fd).norm() <= tolerance * (1.0 + fd.norm()));
    }
}

/// A scalar plant ẋ = a x + b u, u = θ2 − θ1/v with constant v and no gust:
/// x(t) = e^{at} x0 + (e^{at} − 1)/a · b u.
struct ScalarPlant {
  Eigen::MatrixXd A = Eigen::MatrixXd::Constant(1, 1, -3.0);
  Eigen::MatrixXd B = Eigen::MatrixXd::Constant(1, 1, 0.8);
  OpenLoopSegment segment(int samples, double dt, int substeps, double v) const {
    OpenLoopSegment s;
    s.A = &A;
    s.B = &B;
    s.gust_direction = Eigen::VectorXd::Zero(1);
    s.t = Eigen::VectorXd::LinSpaced(samples, 0.0, dt * (samples - 1));
    s.v = Eigen::MatrixXd::Constant(samples, 1, v);
    s.gust_profile = Eigen::MatrixXd::Zero(samples - 1, 3 * substeps);
    s.substeps = substeps;
    return s;
  }
};

}  // namespace

TEST_CASE("bench residual Jacobians by Jets match central differences", "[identification_residuals]") {
  check_jacobians(*sja_sample_residual(3.7, 5.2, 2.0), {{30.0, 12.0}}, 1e-7);
  check_jacobians(*sja_sample_residual_eiv(3.7, 5.2, 2.0, 0.25), {{30.0, 12.0}, {3.9}}, 1e-7);
}

TEST_CASE("bench residual is sqrt(w) (u - theta2 + theta1/v)", "[identification_residuals]") {
  const auto f = sja_sample_residual(4.0, 1.5, 9.0);
  const double theta[2] = {8.0, 3.0};
  const double* p[1] = {theta};
  double r = 0.0;
  REQUIRE(f->evaluate(p, &r, nullptr));
  CHECK(r == Approx(3.0 * (1.5 - (3.0 - 8.0 / 4.0))));
}

TEST_CASE("open-loop prediction converges to the exact solution at fourth order", "[identification_residuals]") {
  const ScalarPlant plant;
  const double th1 = 6.0, th2 = 4.0, v = 2.5, x0 = 0.7, dt = 0.1;
  const int K = 6;
  const double u = th2 - th1 / v, a = plant.A(0, 0), b = plant.B(0, 0);
  std::vector<double> errors;
  for (int substeps : {2, 4, 8, 16}) {
    const OpenLoopSegment seg = plant.segment(K, dt, substeps, v);
    std::vector<double> x(K);
    predict_open_loop(seg, &th1, &th2, 1.0, &x0, x.data());
    double err = 0.0;
    for (int k = 0; k < K; ++k) {
      const double t = k * dt, e = std::exp(a * t);
      err = std::max(err, std::fabs(x[std::size_t(k)] - (e * x0 + (e - 1.0) / a * b * u)));
    }
    errors.push_back(err);
  }
  for (std::size_t i = 1; i < errors.size(); ++i) CHECK(std::log2(errors[i - 1] / errors[i]) == Approx(4.0).margin(0.2));
}

TEST_CASE("output-error segment Jacobians by Jets match central differences", "[identification_residuals]") {
  // A 2-state, 2-array plant with a time-varying voltage and a gust.
  auto A = std::make_shared<Eigen::MatrixXd>(2, 2);
  auto B = std::make_shared<Eigen::MatrixXd>(2, 2);
  *A << -2.0, 0.5, 0.3, -1.0;
  *B << 0.4, -0.2, 0.1, 0.6;
  auto seg = std::make_shared<OpenLoopSegment>();
  const int K = 8, substeps = 2;
  seg->A = A.get();
  seg->B = B.get();
  seg->gust_direction = Eigen::Vector2d(1.0, -0.5);
  seg->t = Eigen::VectorXd::LinSpaced(K, 0.0, 0.7);
  seg->v.resize(K, 2);
  for (int k = 0; k < K; ++k) {
    seg->v(k, 0) = 3.0 + std::sin(k * 0.9);
    seg->v(k, 1) = 2.0 + 0.5 * std::cos(k * 1.3);
  }
  seg->gust_profile = Eigen::MatrixXd::Constant(K - 1, 3 * substeps, 0.2);
  seg->substeps = substeps;
  const Eigen::MatrixXd x_measured = Eigen::MatrixXd::Constant(K, 2, 0.1);
  const auto f = open_loop_segment_residual(seg, x_measured);
  CHECK(f->residual_count() == 2 * K);
  check_jacobians(*f, {{5.0, 4.0}, {3.0, 2.5}, {1.2}, {0.3, -0.2}}, 1e-6);
}
