#include <catch2/catch.hpp>

#include <complex>

#include "model/reference.hpp"
#include "model/scenario_io.hpp"
#include "solvers/ode.hpp"

using namespace sjacert;

namespace {
class ReferenceSystem : public OdeSystem {
 public:
  explicit ReferenceSystem(const ReferenceModel& m) : model_(m) {}
  void derivative(double t, const Eigen::VectorXd& y, Eigen::VectorXd& dy) override {
    dy = model_.A_m * y + model_.B_m * reference_signal(model_.input, t).value;
  }
 private:
  const ReferenceModel& model_;
};

/// Amplitude of each component over the last `periods` periods of a long simulation.
Eigen::VectorXd simulated_amplitude(const ReferenceModel& model, double horizon, double h) {
  ReferenceSystem sys(model);
  const Eigen::Index n = model.B_m.size();
  Eigen::VectorXd y = Eigen::VectorXd::Zero(n), k1(n), amp = Eigen::VectorXd::Zero(n);
  Rk4Stepper rk4(n);
  const double period = 2.0 * M_PI / model.input.frequency;
  const long steps = static_cast<long>(horizon / h);
  for (long k = 0; k < steps; ++k) {
    const double t = k * h;
    sys.derivative(t, y, k1);
    rk4.step(sys, t, h, k1, y);
    if (t > horizon - 2.0 * period) amp = amp.cwiseMax(y.cwiseAbs());
  }
  return amp;
}

Eigen::VectorXd frequency_response_amplitude(const ReferenceModel& m) {
  const Eigen::Index n = m.B_m.size();
  const std::complex<double> jw(0.0, m.input.frequency);
  Eigen::MatrixXcd M = jw * Eigen::MatrixXcd::Identity(n, n) - m.A_m.cast<std::complex<double>>();
  Eigen::VectorXcd G = M.partialPivLu().solve(m.B_m.cast<std::complex<double>>());
  return G.cwiseAbs() * m.input.amplitude;
}
}  // namespace

TEST_CASE("reference model steady-state amplitude equals |(jwI - A_m)^-1 B_m|", "[model][reference]") {
  SECTION("the bantam preset's reference model and delta = sin t") {
    const Scenario s = load_preset("bantam");
    const Eigen::VectorXd expected = frequency_response_amplitude(s.reference);
    // Slowest pole of A_m decays within a few tens of seconds; 60 s leaves e^-40 of the transient.
    const Eigen::VectorXd got = simulated_amplitude(s.reference, 60.0, 2e-4);
    for (Eigen::Index i = 0; i < got.size(); ++i)
      CHECK(got(i) == Approx(expected(i)).epsilon(2e-3).margin(1e-12));
  }
  SECTION("a second-order lightly damped model at another frequency") {
    ReferenceModel m;
    m.A_m = (Eigen::Matrix2d() << 0.0, 1.0, -4.0, -0.8).finished();
    m.B_m = Eigen::Vector2d(0.0, 3.0);
    m.input.kind = ReferenceInput::Kind::Sine;
    m.input.amplitude = 0.5;
    m.input.frequency = 1.7;
    const Eigen::VectorXd expected = frequency_response_amplitude(m);
    const Eigen::VectorXd got = simulated_amplitude(m, 60.0, 1e-3);
    for (Eigen::Index i = 0; i < got.size(); ++i) CHECK(got(i) == Approx(expected(i)).epsilon(2e-3));
  }
}

TEST_CASE("reference derivatives follow from the model", "[model][reference]") {
  ReferenceModel m;
  m.A_m = (Eigen::Matrix2d() << -1.0, 0.3, -0.2, -2.0).finished();
  m.B_m = Eigen::Vector2d(1.0, -0.5);
  m.input.frequency = 2.0;
  const Eigen::Vector2d xm(0.4, -0.1);
  const double t = 0.37;
  const ReferenceDerivatives d = reference_derivatives(m, xm, t);
  // Finite differences of x_m' along the flow: x_m'' = d/dt (A_m x_m + B_m δ).
  const double h = 1e-5;
  auto xdot = [&](const Eigen::VectorXd& x, double tt) {
    return Eigen::VectorXd(m.A_m * x + m.B_m * reference_signal(m.input, tt).value);
  };
  const Eigen::VectorXd fd = (xdot(xm + h * d.xm_dot, t + h) - xdot(xm - h * d.xm_dot, t - h)) / (2 * h);
  CHECK((fd - d.xm_ddot).norm() < 1e-7);
  const ReferenceSignal sig = reference_signal(m.input, t);
  CHECK(sig.rate == Approx(2.0 * std::cos(2.0 * t)));
  CHECK(sig.acceleration == Approx(-4.0 * std::sin(2.0 * t)));
}
