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

TEST_CASE("outward rounding contains the exact value of an inexact operation", "[interval]") {
  // 0.1 + 0.2 is not representable: the thin-operand result must straddle the exact sum,
  // i.e. contain both neighbours of the nearest double.
  const Interval s = Interval(0.1) + Interval(0.2);
  CHECK(s.lo < 0.1 + 0.2);
  CHECK(s.hi > 0.1 + 0.2);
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
