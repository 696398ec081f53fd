#include "solvers/interval.hpp"

namespace sjacert {

Interval operator*(Interval a, Interval b) {
  if (a.is_point() && b.is_point()) {
    const double p = a.lo * b.lo;
    return outward(p, p);
  }
  const double p1 = a.lo * b.lo, p2 = a.lo * b.hi, p3 = a.hi * b.lo, p4 = a.hi * b.hi;
  // 0·∞ = NaN would poison the bounds; an infinite operand can only widen the result.
  if (std::isnan(p1) || std::isnan(p2) || std::isnan(p3) || std::isnan(p4)) return Interval::entire();
  return outward(std::min({p1, p2, p3, p4}), std::max({p1, p2, p3, p4}));
}

Interval operator/(Interval a, Interval b) {
  if (b.contains_zero()) return Interval::entire();
  const double q1 = a.lo / b.lo, q2 = a.lo / b.hi, q3 = a.hi / b.lo, q4 = a.hi / b.hi;
  if (std::isnan(q1) || std::isnan(q2) || std::isnan(q3) || std::isnan(q4)) return Interval::entire();
  return outward(std::min({q1, q2, q3, q4}), std::max({q1, q2, q3, q4}));
}

Interval sqr(Interval a) {
  const double l = a.mig(), h = a.mag();
  return {l == 0.0 ? 0.0 : next_down(l * l), next_up(h * h)};
}

Interval sqrt(Interval a) {
  const double l = std::max(a.lo, 0.0), h = std::max(a.hi, 0.0);
  return {l == 0.0 ? 0.0 : next_down(std::sqrt(l)), next_up(std::sqrt(h))};
}

}  // namespace sjacert
