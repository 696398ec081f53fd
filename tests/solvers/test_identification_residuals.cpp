#include <catch2/catch.hpp>

#include <cmath>

#include "model/open_loop_plant.hpp"
#include "solvers/identification/identification_residuals.hpp"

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

/// The scalar plant ẋ = a x + b u discretized over Δ for u linear in time, in closed form:
/// Φ = e^{aΔ}, Γ0 = b (e^{aΔ} − 1)/a, Γ1 = b (e^{aΔ} − 1 − aΔ)/(a² Δ).
SampledPlant scalar_plant(double a, double b, double dt) {
  const double e = std::exp(a * dt);
  SampledPlant p;
  p.Phi = Eigen::MatrixXd::Constant(1, 1, e);
  p.Gamma0 = Eigen::MatrixXd::Constant(1, 1, b * (e - 1.0) / a);
  p.Gamma1 = Eigen::MatrixXd::Constant(1, 1, b * (e - 1.0 - a * dt) / (a * a * dt));
  return p;
}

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

TEST_CASE("the one-step prediction is exact for an input linear in time", "[identification_residuals]") {
  const double a = -3.0, b = 0.8, th1 = 6.0, th2 = 4.0, x0 = 0.7, dt = 0.1;
  const int K = 6;
  // w(t) = w0 + w1 t, so u(t) = θ2 − θ1 w0 − θ1 w1 t = α + β t.
  const double w0 = 0.4, w1 = 0.15, alpha = th2 - th1 * w0, beta = -th1 * w1;
  auto exact = [&](double t) {
    const double e = std::exp(a * t);
    return e * x0 + b * (alpha * (e - 1.0) / a + beta * (e - 1.0 - a * t) / (a * a));
  };
  SampledLog log;
  log.plants = {scalar_plant(a, b, dt)};
  log.plant_of.assign(K - 1, 0);
  log.x.resize(K, 1);
  log.w.resize(K, 1);
  for (int k = 0; k < K; ++k) {
    log.x(k, 0) = exact(k * dt);
    log.w(k, 0) = w0 + w1 * k * dt;
  }
  log.gust = Eigen::MatrixXd::Zero(K - 1, 1);
  std::vector<double> x(K - 1);
  predict_one_step(log, &th1, &th2, 1.0, x.data());
  for (int k = 0; k + 1 < K; ++k) CHECK(x[std::size_t(k)] == Approx(exact((k + 1) * dt)).epsilon(1e-13));
  // The gust term enters scaled by s.
  log.gust.setConstant(0.25);
  std::vector<double> y(K - 1);
  predict_one_step(log, &th1, &th2, 2.0, y.data());
  for (int k = 0; k + 1 < K; ++k) CHECK(y[std::size_t(k)] - x[std::size_t(k)] == Approx(0.5));
}

TEST_CASE("one-step residual Jacobians by Jets match central differences", "[identification_residuals]") {
  // A 2-state, 2-array plant with a time-varying voltage, two interval lengths and a gust.
  auto log = std::make_shared<SampledLog>();
  const int K = 8;
  SampledPlant p1, p2;
  p1.Phi = (Eigen::Matrix2d() << 0.9, 0.05, 0.03, 0.8).finished();
  p1.Gamma0 = (Eigen::Matrix2d() << 0.04, -0.02, 0.01, 0.06).finished();
  p1.Gamma1 = 0.5 * p1.Gamma0;
  p2.Phi = 0.9 * p1.Phi;
  p2.Gamma0 = 1.5 * p1.Gamma0;
  p2.Gamma1 = 0.7 * p1.Gamma0;
  log->plants = {p1, p2};
  log->plant_of = {0, 1, 0, 0, 1, 1, 0};
  log->x.resize(K, 2);
  log->w.resize(K, 2);
  for (int k = 0; k < K; ++k) {
    log->x(k, 0) = std::cos(k * 0.4);
    log->x(k, 1) = 0.3 * std::sin(k * 0.7);
    log->w(k, 0) = 1.0 / (3.0 + std::sin(k * 0.9));
    log->w(k, 1) = 1.0 / (2.0 + 0.5 * std::cos(k * 1.3));
  }
  log->gust = Eigen::MatrixXd::Constant(K - 1, 2, 0.2);
  const auto f = one_step_residual(log);
  CHECK(f->residual_count() == 2 * (K - 1));
  check_jacobians(*f, {{5.0, 4.0}, {3.0, 2.5}, {1.2}}, 1e-6);
}
