#include "model/gust.hpp"

#include <cmath>
#include <numbers>

namespace sjacert {

double gust_duration(const Gust& gust) { return 2.0 * gust.H / gust.V0; }

namespace {
/// Where the gust acts: s = V0 (t − onset) ∈ [0, 2H].
bool in_gust(const Gust& gust, double t) {
  const double s = gust.V0 * (t - gust.onset);
  return gust.enabled && !(s < 0.0 || s > 2.0 * gust.H);
}
double angular_rate(const Gust& gust) { return std::numbers::pi * gust.V0 / gust.H; }  // rad/s
double amplitude(const Gust& gust) { return gust.U_ds / (2.0 * gust.V0); }
}  // namespace

double gust_value(const Gust& gust, double t) {
  if (!in_gust(gust, t)) return 0.0;
  return amplitude(gust) * (1.0 - std::cos(angular_rate(gust) * (t - gust.onset)));
}

GustProfile gust_profile(const Gust& gust, double t) {
  GustProfile p;
  if (!in_gust(gust, t)) return p;
  const double w = angular_rate(gust);
  const double a = amplitude(gust);
  const double phase = w * (t - gust.onset);
  p.value = gust_value(gust, t);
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
