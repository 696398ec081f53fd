#include "solvers/trust_region.hpp"

#include <algorithm>
#include <cmath>

namespace sjacert {

TrustRegionMax trust_region_max(const Eigen::VectorXd& lambda, const Eigen::MatrixXd& U, const Eigen::VectorXd& g,
                                double R, TrustRegionOutput output) {
  const bool want_point = output == TrustRegionOutput::ValueAndPoint;
  TrustRegionMax out;
  const Eigen::Index n = lambda.size();
  const double lmax = lambda(n - 1);
  const Eigen::VectorXd gh = U.transpose() * g;
  const double gnorm = gh.norm();
  auto value_at = [&](double t) {  // U(λ_max + t)
    double v = 0.5 * (lmax + t) * R * R;
    for (Eigen::Index i = 0; i < n; ++i) v += 0.5 * gh(i) * gh(i) / (lmax + t - lambda(i));
    return v;
  };
  auto phi = [&](double t) {
    double s = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double d = lmax + t - lambda(i);
      s += gh(i) * gh(i) / (d * d);
    }
    return s;
  };
  double t = 0.0;
  if (gnorm == 0.0 || R == 0.0) {
    // g = 0: the max is ½λ_max R² exactly (e along the top eigenvector); R = 0: the value 0.
    out.value = 0.5 * lmax * R * R;
    if (want_point) out.point = R * U.col(n - 1);
    return out;
  }
  // φ decreases from +∞ (or a finite value in the hard case) to 0 on t ∈ (0, ∞); at
  // t_hi = ‖g‖/R every denominator is ≥ t_hi, so φ(t_hi) ≤ R².
  const double t_lo = 1e-13 * std::max(1.0, std::abs(lmax));
  double hi = std::max(gnorm / R, t_lo);
  if (phi(t_lo) <= R * R) {
    t = t_lo;  // hard case (or nearly): U is nondecreasing in t, its infimum is at t → 0
  } else {
    double lo = t_lo;
    for (int it = 0; it < 200 && hi > lo * (1.0 + 1e-15); ++it) {
      const double mid = std::sqrt(lo * hi);
      (phi(mid) > R * R ? lo : hi) = mid;
    }
    t = hi;
  }
  out.value = value_at(t);
  if (want_point) {
    Eigen::VectorXd w(n);
    for (Eigen::Index i = 0; i < n; ++i) w(i) = gh(i) / (lmax + t - lambda(i));
    Eigen::VectorXd e = U * w;
    const double en = e.norm();
    out.point = en > 0.0 ? Eigen::VectorXd(e * (R / en)) : Eigen::VectorXd(R * U.col(n - 1));
  }
  return out;
}

}  // namespace sjacert
