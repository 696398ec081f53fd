#include "solvers/ode.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "solvers/option_check.hpp"

namespace sjacert {

Rk4Stepper::Rk4Stepper(Eigen::Index n) : k2_(n), k3_(n), k4_(n), stage_(n) {}

void Rk4Stepper::step(OdeSystem& sys, double t, double h, const Eigen::VectorXd& k1,
                      Eigen::VectorXd& y) {
  assert(k1.size() == y.size() && y.size() == stage_.size());
  stage_ = y + (0.5 * h) * k1;
  sys.derivative(t + 0.5 * h, stage_, k2_);
  stage_ = y + (0.5 * h) * k2_;
  sys.derivative(t + 0.5 * h, stage_, k3_);
  stage_ = y + h * k3_;
  sys.derivative(t + h, stage_, k4_);
  y += (h / 6.0) * (k1 + 2.0 * k2_ + 2.0 * k3_ + k4_);
}

namespace {
// Dormand–Prince 5(4) tableau (Hairer, Nørsett, Wanner, Solving ODEs I, Table 5.2).
constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
constexpr double a21 = 1.0 / 5;
constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                 a54 = -212.0 / 729;
constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                 a65 = -5103.0 / 18656;
constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784,
                 b6 = 11.0 / 84;
// e = b (5th order) − b̂ (4th order).
constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                 e6 = 22.0 / 525, e7 = -1.0 / 40;
}  // namespace

void AdaptiveStepOptions::validate() const {
  using option_check::require;
  constexpr std::string_view o = "AdaptiveStepOptions";
  require(abs_tol >= 0.0 && std::isfinite(abs_tol), o, "abs_tol", abs_tol, "must be finite and >= 0");
  require(rel_tol >= 0.0 && std::isfinite(rel_tol), o, "rel_tol", rel_tol, "must be finite and >= 0");
  require(abs_tol + rel_tol > 0.0, o, "rel_tol", rel_tol, "abs_tol and rel_tol must not both be 0");
  require(min_step > 0.0 && std::isfinite(min_step), o, "min_step", min_step, "must be finite and > 0");
  require(safety > 0.0 && safety <= 1.0, o, "safety", safety, "must lie in (0, 1]");
  require(min_factor > 0.0 && min_factor <= 1.0, o, "min_factor", min_factor, "must lie in (0, 1]");
  require(max_factor >= 1.0 && std::isfinite(max_factor), o, "max_factor", max_factor, "must be finite and >= 1");
}

DormandPrince54Stepper::DormandPrince54Stepper(Eigen::Index n, AdaptiveStepOptions options)
    : options_(options), k2_(n), k3_(n), k4_(n), k5_(n), k6_(n), k7_(n), stage_(n), y5_(n), err_(n) {
  options_.validate();
}

AdaptiveStepOutcome DormandPrince54Stepper::step(OdeSystem& sys, double t, double h, double t_end,
                                                 const Eigen::VectorXd& k1, Eigen::VectorXd& y) {
  AdaptiveStepOutcome out;
  const Eigen::Index n = y.size();
  for (;;) {
    bool at_floor = h <= options_.min_step;
    if (at_floor) h = options_.min_step;
    if (t + h > t_end) {
      h = t_end - t;
      at_floor = false;  // a short final step is not a failure of the error control
    }
    stage_ = y + h * a21 * k1;
    sys.derivative(t + c2 * h, stage_, k2_);
    stage_ = y + h * (a31 * k1 + a32 * k2_);
    sys.derivative(t + c3 * h, stage_, k3_);
    stage_ = y + h * (a41 * k1 + a42 * k2_ + a43 * k3_);
    sys.derivative(t + c4 * h, stage_, k4_);
    stage_ = y + h * (a51 * k1 + a52 * k2_ + a53 * k3_ + a54 * k4_);
    sys.derivative(t + c5 * h, stage_, k5_);
    stage_ = y + h * (a61 * k1 + a62 * k2_ + a63 * k3_ + a64 * k4_ + a65 * k5_);
    sys.derivative(t + h, stage_, k6_);
    y5_ = y + h * (b1 * k1 + b3 * k3_ + b4 * k4_ + b5 * k5_ + b6 * k6_);
    sys.derivative(t + h, y5_, k7_);
    err_ = h * (e1 * k1 + e3 * k3_ + e4 * k4_ + e5 * k5_ + e6 * k6_ + e7 * k7_);

    double sum = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double sc = options_.abs_tol + options_.rel_tol * std::max(std::abs(y(i)), std::abs(y5_(i)));
      const double q = err_(i) / sc;
      sum += q * q;
    }
    const double err = std::sqrt(sum / static_cast<double>(n));
    const double factor =
        err > 0.0 ? std::clamp(options_.safety * std::pow(err, -0.2), options_.min_factor,
                               options_.max_factor)
                  : options_.max_factor;
    const bool finite = std::isfinite(err);
    if ((finite && err <= 1.0) || at_floor) {
      out.h_taken = h;
      out.h_next = std::max(h * (finite ? factor : options_.min_factor), options_.min_step);
      out.forced = !(finite && err <= 1.0);
      out.error_norm = err;
      y = y5_;
      return out;
    }
    ++out.rejected;
    h *= finite ? std::min(factor, 1.0) : options_.min_factor;
  }
}

}  // namespace sjacert
