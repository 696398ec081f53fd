#include "model/gust.hpp"

#include <cmath>
#include <numbers>

namespace sjacert {

double gust_duration(const Gust& gust) { return 2.0 * gust.H / gust.V0; }

GustProfile gust_profile(const Gust& gust, double t) {
  GustProfile p;
  if (!gust.enabled) return p;
  const double s = gust.V0 * (t - gust.onset);
  if (s < 0.0 || s > 2.0 * gust.H) return p;
  const double w = std::numbers::pi * gust.V0 / gust.H;  // angular rate of the cosine, rad/s
  const double a = gust.U_ds / (2.0 * gust.V0);
  const double phase = w * (t - gust.onset);
  p.value = a * (1.0 - std::cos(phase));
  p.rate = a * w * std::sin(phase);
  p.acceleration = a * w * w * std::cos(phase);
  return p;
}

void gust_force(const Gust& gust, double t, Eigen::Ref<Eigen::VectorXd> f) {
  if (!gust.enabled) {
    f.setZero();
    return;
  }
  f = gust.direction * gust_profile(gust, t).value;
}

}  // namespace sjacert
