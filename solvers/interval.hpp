#pragma once
/// Closed real intervals with outward rounding, for rigorous enclosures.
///
/// Soundness argument.  Under IEEE 754 round-to-nearest (the C++ default, never changed by
/// sjacert) the results of +, −, ×, ÷ and sqrt are correctly rounded: the computed value r
/// and the exact value x differ by at most half an ulp of r, so x lies in
/// [next_down(r), next_up(r)].  Every operation below computes its end points in floating
/// point and then moves the lower end one ulp down and the upper end one ulp up, so the
/// resulting interval contains every exact result of the operation applied to members of the
/// operands (the "inclusion property").  The rounding mode is not touched, so this holds
/// whatever other threads do.  Overflow gives ±∞ (still an enclosure); a division by an
/// interval containing 0 gives the whole line.  Empty intervals are not represented.
///
/// The cost is one ulp per operation, i.e. enclosures are slightly wider than with directed
/// rounding; that is irrelevant next to the dependency effect of interval arithmetic.

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>

namespace sjacert {

/// The next larger double (identity on +∞ and NaN); allocation- and libm-free.
inline double next_up(double x) {
  if (std::isnan(x) || x == std::numeric_limits<double>::infinity()) return x;
  if (x == 0.0) return std::numeric_limits<double>::denorm_min();
  auto bits = std::bit_cast<std::uint64_t>(x);
  bits = x > 0.0 ? bits + 1 : bits - 1;
  return std::bit_cast<double>(bits);
}

/// The next smaller double (identity on −∞ and NaN).
inline double next_down(double x) { return -next_up(-x); }

struct Interval {
  double lo = 0.0;
  double hi = 0.0;

  constexpr Interval() = default;
  /// A point interval; exact (no widening), since the value is representable.
  constexpr Interval(double x) : lo(x), hi(x) {}  // NOLINT: implicit on purpose
  constexpr Interval(double l, double h) : lo(l), hi(h) {}

  double mid() const { return lo == hi ? lo : 0.5 * lo + 0.5 * hi; }
  double width() const { return hi - lo; }
  double radius() const { return 0.5 * (hi - lo); }
  bool contains(double x) const { return lo <= x && x <= hi; }
  bool contains_zero() const { return lo <= 0.0 && 0.0 <= hi; }
  bool is_point() const { return lo == hi; }
  /// Largest absolute value of a member.
  double mag() const { return std::max(std::fabs(lo), std::fabs(hi)); }
  /// Smallest absolute value of a member.
  double mig() const { return contains_zero() ? 0.0 : std::min(std::fabs(lo), std::fabs(hi)); }
  static Interval entire() {
    return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  }
};

/// [lo, hi] widened by one ulp on each side: the enclosure of a correctly rounded result.
inline Interval outward(double lo, double hi) { return {next_down(lo), next_up(hi)}; }

inline Interval operator+(Interval a, Interval b) { return outward(a.lo + b.lo, a.hi + b.hi); }
inline Interval operator-(Interval a, Interval b) { return outward(a.lo - b.hi, a.hi - b.lo); }
inline Interval operator-(Interval a) { return {-a.hi, -a.lo}; }  // exact
// × and ÷ are inline (as + and −): the interval evaluators spend most of their time in them.
inline Interval operator*(Interval a, Interval b) {
  if (a.is_point() && b.is_point()) {
    const double p = a.lo * b.lo;
    return outward(p, p);
  }
  const double p1 = a.lo * b.lo, p2 = a.lo * b.hi, p3 = a.hi * b.lo, p4 = a.hi * b.hi;
  // 0·∞ = NaN would poison the bounds; an infinite operand can only widen the result.
  if (std::isnan(p1) || std::isnan(p2) || std::isnan(p3) || std::isnan(p4)) return Interval::entire();
  return outward(std::min({p1, p2, p3, p4}), std::max({p1, p2, p3, p4}));
}
/// Whole line when b contains 0.
inline Interval operator/(Interval a, Interval b) {
  if (b.contains_zero()) return Interval::entire();
  const double q1 = a.lo / b.lo, q2 = a.lo / b.hi, q3 = a.hi / b.lo, q4 = a.hi / b.hi;
  if (std::isnan(q1) || std::isnan(q2) || std::isnan(q3) || std::isnan(q4)) return Interval::entire();
  return outward(std::min({q1, q2, q3, q4}), std::max({q1, q2, q3, q4}));
}
inline Interval& operator+=(Interval& a, Interval b) { return a = a + b; }
inline Interval& operator-=(Interval& a, Interval b) { return a = a - b; }
inline Interval& operator*=(Interval& a, Interval b) { return a = a * b; }
inline Interval& operator/=(Interval& a, Interval b) { return a = a / b; }

/// {|x| : x ∈ a} (exact).
inline Interval abs(Interval a) { return {a.mig(), a.mag()}; }
/// {x² : x ∈ a}, tighter than a·a when a contains 0.
Interval sqr(Interval a);
/// {√x : x ∈ a, x ≥ 0}; a.lo < 0 is clipped to 0 (callers pass sums of squares).
Interval sqrt(Interval a);
inline Interval min(Interval a, Interval b) { return {std::min(a.lo, b.lo), std::min(a.hi, b.hi)}; }
inline Interval max(Interval a, Interval b) { return {std::max(a.lo, b.lo), std::max(a.hi, b.hi)}; }
/// Smallest interval containing both.
inline Interval hull(Interval a, Interval b) { return {std::min(a.lo, b.lo), std::max(a.hi, b.hi)}; }
/// Intersection of two enclosures of the same quantity.  Both contain the true value, so the
/// intersection is never empty in exact terms; if rounding made it look empty (impossible with
/// outward rounding, but guarded anyway) the hull is returned, which is still an enclosure.
inline Interval intersect(Interval a, Interval b) {
  const Interval c{std::max(a.lo, b.lo), std::min(a.hi, b.hi)};
  return c.lo <= c.hi ? c : hull(a, b);
}

}  // namespace sjacert
