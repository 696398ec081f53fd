// Interval arithmetic: the inclusion property on random operands.
#include <random>

#include <catch2/catch.hpp>

#include "solvers/interval.hpp"

using sjacert::Interval;

namespace {
/// A random interval and a random member of it.
struct Sample {
  Interval x;
  double member;
};
Sample draw(std::mt19937_64& gen) {
  std::uniform_real_distribution<double> u(-3.0, 3.0), t(0.0, 1.0);
  double a = u(gen), b = u(gen);
  if (a > b) std::swap(a, b);
  return {{a, b}, a + t(gen) * (b - a)};
}
}  // namespace

TEST_CASE("next_up / next_down step one ulp outward", "[interval]") {
  for (double x : {1.0, -1.0, 0.0, 1e-310, -3.5e300}) {
    CHECK(sjacert::next_up(x) > x);
    CHECK(sjacert::next_down(x) < x);
    CHECK(sjacert::next_up(x) == std::nextafter(x, INFINITY));
    CHECK(sjacert::next_down(x) == std::nextafter(x, -INFINITY));
  }
}

TEST_CASE("interval operations enclose the exact results of members", "[interval]") {
  std::mt19937_64 gen(12345);
  for (int trial = 0; trial < 20000; ++trial) {
    const Sample a = draw(gen), b = draw(gen);
    // long double carries 64 mantissa bits on x86: the double results are checked against a
    // more accurate value of the same operation on the same members.
    const long double x = a.member, y = b.member;
    CHECK((a.x + b.x).contains(static_cast<double>(x + y)));
    CHECK((a.x - b.x).contains(static_cast<double>(x - y)));
    CHECK((a.x * b.x).contains(static_cast<double>(x * y)));
    const Interval q = a.x / b.x;
    if (!b.x.contains_zero()) CHECK(q.contains(static_cast<double>(x / y)));
    else CHECK((q.lo == -INFINITY && q.hi == INFINITY));
    CHECK(sjacert::abs(a.x).contains(std::fabs(a.member)));
    CHECK(sjacert::sqr(a.x).contains(static_cast<double>(x * x)));
    CHECK(sjacert::sqrt(sjacert::abs(a.x)).contains(std::sqrt(std::fabs(a.member))));
  }
}

namespace {
/// The exact result of a floating-point operation as r + e with r = fl(result) and e exact
/// (error-free transformations: Knuth's TwoSum, and fma for the product and the division
/// remainder), so containment can be decided without rounding: lo ≤ r + e ⇔ lo − r ≤ e, where
/// lo − r is exact because lo and r are neighbours (Sterbenz).
struct Exact {
  double r;
  double e;
};
Exact two_sum(double a, double b) {
  const double r = a + b, bb = r - a;
  return {r, (a - (r - bb)) + (b - bb)};
}
Exact two_product(double a, double b) {
  const double r = a * b;
  return {r, std::fma(a, b, -r)};
}
/// [lo, hi] ∋ r + e, decided exactly.
bool contains_exact(Interval x, Exact v) { return x.lo - v.r <= v.e && v.e <= x.hi - v.r; }
/// [lo, hi] ∋ a/b with r = fl(a/b): a/b − r = ρ/b for the exact remainder ρ = a − r b (fma), and
/// lo − r, hi − r are ± one ulp, powers of two, so (lo − r)·b and (hi − r)·b are exact too.
bool contains_quotient(Interval x, double a, double b) {
  const double r = a / b, rho = std::fma(-r, b, a);
  const double lo = (x.lo - r) * b, hi = (x.hi - r) * b;
  return b > 0.0 ? lo <= rho && rho <= hi : hi <= rho && rho <= lo;
}
}  // namespace

TEST_CASE("outward rounding contains the exact value of an inexact operation", "[interval]") {
  // (1 + 2⁻⁵²)² = 1 + 2⁻⁵¹ + 2⁻¹⁰⁴: round to nearest gives 1 + 2⁻⁵¹, below the exact value,
  // so the point interval [fl, fl] would not contain it; the outward one must.
  const double a = 1.0 + 0x1.0p-52;
  const Exact sq = two_product(a, a);
  REQUIRE(sq.e == 0x1.0p-104);
  CHECK_FALSE(contains_exact(Interval(sq.r), sq));
  CHECK(contains_exact(Interval(a) * Interval(a), sq));
  // The same on random thin operands, where most results are inexact: every enclosure contains
  // the exact sum, difference, product and quotient.
  std::mt19937_64 gen(77);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  int inexact = 0, contained = 0;
  const int trials = 20000;
  for (int k = 0; k < trials; ++k) {
    const double x = u(gen), y = u(gen);
    const Exact ops[] = {two_sum(x, y), two_sum(x, -y), two_product(x, y)};
    const Interval encl[] = {Interval(x) + Interval(y), Interval(x) - Interval(y), Interval(x) * Interval(y)};
    for (int i = 0; i < 3; ++i) {
      if (ops[i].e != 0.0) ++inexact;
      if (contains_exact(encl[i], ops[i])) ++contained;
    }
    if (contains_quotient(Interval(x) / Interval(y), x, y)) ++contained;
  }
  CHECK(contained == 4 * trials);
  CHECK(inexact > trials);  // the test is about inexact results: most products, half the sums
  // Exact dyadic result: still contained.
  const Interval t = Interval(0.5) * Interval(0.25);
  CHECK(t.contains(0.125));
}

TEST_CASE("intersection and hull of enclosures", "[interval]") {
  const Interval a{0.0, 2.0}, b{1.0, 3.0};
  CHECK(sjacert::intersect(a, b).lo == 1.0);
  CHECK(sjacert::intersect(a, b).hi == 2.0);
  CHECK(sjacert::hull(a, b).lo == 0.0);
  CHECK(sjacert::hull(a, b).hi == 3.0);
  CHECK(Interval(-1.0, 2.0).mig() == 0.0);
  CHECK(Interval(-3.0, 2.0).mag() == 3.0);
}
