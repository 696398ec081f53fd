#include <catch2/catch.hpp>

#include <cmath>

#include "solvers/ode.hpp"

using namespace sjacert;

namespace {
/// y' = [[-a, w], [-w, -a]] y: y(t) = e^{-a t} R(w t) y0 with R the rotation by −wt.
class DampedRotation : public OdeSystem {
 public:
  DampedRotation(double a, double w) : a_(a), w_(w) {}
  void derivative(double, const Eigen::VectorXd& y, Eigen::VectorXd& dy) override {
    dy(0) = -a_ * y(0) + w_ * y(1);
    dy(1) = -w_ * y(0) - a_ * y(1);
    ++evaluations;
  }
  Eigen::VectorXd exact(double t, const Eigen::VectorXd& y0) const {
    const double c = std::cos(w_ * t), s = std::sin(w_ * t), d = std::exp(-a_ * t);
    Eigen::VectorXd y(2);
    y(0) = d * (c * y0(0) + s * y0(1));
    y(1) = d * (-s * y0(0) + c * y0(1));
    return y;
  }
  long evaluations = 0;
 private:
  double a_, w_;
};

double rk4_error(double h, double T) {
  DampedRotation sys(0.3, 2.0);
  Eigen::VectorXd y0(2);
  y0 << 1.0, -0.5;
  Eigen::VectorXd y = y0, k1(2);
  Rk4Stepper rk4(2);
  const long steps = std::lround(T / h);
  for (long k = 0; k < steps; ++k) {
    sys.derivative(k * h, y, k1);
    rk4.step(sys, k * h, h, k1, y);
  }
  return (y - sys.exact(T, y0)).norm();
}
}  // namespace

TEST_CASE("RK4 converges with order 4", "[solvers][ode]") {
  const double T = 5.0;
  const double e1 = rk4_error(0.05, T), e2 = rk4_error(0.025, T), e3 = rk4_error(0.0125, T);
  const double order1 = std::log2(e1 / e2), order2 = std::log2(e2 / e3);
  INFO("errors " << e1 << " " << e2 << " " << e3);
  CHECK(order1 == Approx(4.0).margin(0.15));
  CHECK(order2 == Approx(4.0).margin(0.15));
}

TEST_CASE("Dormand-Prince 5(4) meets its tolerance and refines with it", "[solvers][ode]") {
  const double T = 8.0;
  double previous_error = 0.0;
  for (double tol : {1e-6, 1e-9}) {
    AdaptiveStepOptions opts;
    opts.abs_tol = tol;
    opts.rel_tol = tol;
    DampedRotation sys(0.3, 2.0);
    DormandPrince54Stepper dp(2, opts);
    Eigen::VectorXd y0(2);
    y0 << 1.0, -0.5;
    Eigen::VectorXd y = y0, k1(2);
    double t = 0.0, h = 0.1;
    long forced = 0;
    while (t < T) {
      sys.derivative(t, y, k1);
      const AdaptiveStepOutcome out = dp.step(sys, t, h, T, k1, y);
      CHECK(out.error_norm <= 1.0);
      forced += out.forced;
      t += out.h_taken;
      h = out.h_next;
    }
    CHECK(t == Approx(T));
    CHECK(forced == 0);
    // Global error stays within a modest multiple of the local tolerance over this horizon.
    const double error = (y - sys.exact(T, y0)).norm();
    INFO("tol " << tol << " error " << error);
    CHECK(error < 50.0 * tol);
    if (previous_error > 0.0) CHECK(error < previous_error);
    previous_error = error;
  }
}

TEST_CASE("Dormand-Prince 5(4) does not step past the end point", "[solvers][ode]") {
  DampedRotation sys(1.0, 0.0);
  DormandPrince54Stepper dp(2, {});
  Eigen::VectorXd y = Eigen::VectorXd::Ones(2), k1(2);
  sys.derivative(0.0, y, k1);
  const AdaptiveStepOutcome out = dp.step(sys, 0.0, 10.0, 0.25, k1, y);
  CHECK(out.h_taken <= 0.25);
}
