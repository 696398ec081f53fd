#pragma once
/// FAR discrete 1-cosine gust, eq. (4), with its first two time derivatives in closed form.

#include <Eigen/Dense>

#include "model/scenario.hpp"

namespace sjacert {

/// Scalar profile φ(t) = (1/V0)(U_ds/2)(1 − cos(π s/H)), s = V0 (t − onset) ∈ [0, 2H],
/// and its derivatives; zero outside the gust (and when the gust is disabled).
struct GustProfile {
  double value = 0.0;
  double rate = 0.0;          ///< dφ/dt
  double acceleration = 0.0;  ///< d²φ/dt²
};

GustProfile gust_profile(const Gust& gust, double t);

/// φ(t) alone: the same value as gust_profile(gust, t).value, without the derivatives.
double gust_value(const Gust& gust, double t);

/// Duration of the gust, 2H/V0 (s).
double gust_duration(const Gust& gust);

/// f(t) = g φ(t), written into `f` (size n, no allocation when sized).
void gust_force(const Gust& gust, double t, Eigen::Ref<Eigen::VectorXd> f);

}  // namespace sjacert
