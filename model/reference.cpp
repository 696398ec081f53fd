#include "model/reference.hpp"

#include <cmath>

namespace sjacert {

ReferenceSignal reference_signal(const ReferenceInput& input, double t) {
  ReferenceSignal s;
  switch (input.kind) {
    case ReferenceInput::Kind::Sine: {
      const double w = input.frequency;
      const double arg = w * t + input.phase;
      s.value = reference_value(input, t);
      s.rate = input.amplitude * w * std::cos(arg);
      s.acceleration = -input.amplitude * w * w * std::sin(arg);
      break;
    }
    case ReferenceInput::Kind::Step:
      s.value = reference_value(input, t);
      break;
    case ReferenceInput::Kind::Zero:
      break;
  }
  return s;
}

double reference_value(const ReferenceInput& input, double t) {
  switch (input.kind) {
    case ReferenceInput::Kind::Sine: return input.amplitude * std::sin(input.frequency * t + input.phase);
    case ReferenceInput::Kind::Step: return t >= input.step_time ? input.amplitude : 0.0;
    case ReferenceInput::Kind::Zero: break;
  }
  return 0.0;
}

ReferenceDerivatives reference_derivatives(const ReferenceModel& model, const Eigen::VectorXd& xm,
                                           double t) {
  const ReferenceSignal d = reference_signal(model.input, t);
  ReferenceDerivatives r;
  r.xm_dot = model.A_m * xm + model.B_m * d.value;
  r.xm_ddot = model.A_m * r.xm_dot + model.B_m * d.rate;
  r.xm_dddot = model.A_m * r.xm_ddot + model.B_m * d.acceleration;
  return r;
}

}  // namespace sjacert
