// Branch and bound on functions whose minimum is known in closed form.
#include <catch2/catch.hpp>

#include "solvers/branch_and_bound.hpp"
#include "solvers/interval.hpp"

using namespace sjacert;

namespace {
/// f(x, y) = (x − 0.3)² + (y + 0.2)² − 1 with a natural interval extension: min −1 at (0.3, −0.2).
BoxBounder paraboloid() {
  return [](const double* lo, const double* hi, BoxBound& out) {
    const Interval x(lo[0], hi[0]), y(lo[1], hi[1]);
    const Interval f = sqr(x - Interval(0.3)) + sqr(y + Interval(0.2)) - Interval(1.0);
    out.lower = f.lo;
    const Interval px(out.point[0]), py(out.point[1]);
    out.upper = (sqr(px - Interval(0.3)) + sqr(py + Interval(0.2)) - Interval(1.0)).hi;
  };
}
}  // namespace

TEST_CASE("minimisation brackets the known minimum within the tolerance", "[branch_and_bound]") {
  BranchAndBoundOptions o;
  o.abs_tolerance = 1e-8;
  o.rel_tolerance = 0.0;
  const auto r = branch_and_bound_minimize(paraboloid(), Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1), o);
  REQUIRE(r.status == BranchAndBoundStatus::Converged);
  CHECK(r.lower <= -1.0);
  CHECK(r.upper >= -1.0);
  CHECK(r.upper - r.lower <= 1e-8 + 1e-15);
  CHECK(r.point(0) == Approx(0.3).margin(1e-3));
  CHECK(r.point(1) == Approx(-0.2).margin(1e-3));
}

TEST_CASE("decision mode proves a true bound and refutes a false one", "[branch_and_bound]") {
  BranchAndBoundOptions o;
  o.threshold = -1.01;
  const auto proved = branch_and_bound_minimize(paraboloid(), Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1), o);
  CHECK(proved.status == BranchAndBoundStatus::Proved);
  CHECK(proved.lower > -1.01);
  o.threshold = -0.99;
  const auto refuted = branch_and_bound_minimize(paraboloid(), Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1), o);
  REQUIRE(refuted.status == BranchAndBoundStatus::Counterexample);
  const double x = refuted.point(0), y = refuted.point(1);
  CHECK((x - 0.3) * (x - 0.3) + (y + 0.2) * (y + 0.2) - 1.0 <= -0.99);
}

TEST_CASE("monotonicity reduces a box to its face", "[branch_and_bound]") {
  // f(x, y) = x + y on [1, 2]²: min 2 at (1, 1); the bounder reports monotone increase.
  long calls = 0;
  BoxBounder f = [&](const double* lo, const double* hi, BoxBound& out) {
    ++calls;
    out.lower = (Interval(lo[0]) + Interval(lo[1])).lo;
    out.upper = (Interval(out.point[0]) + Interval(out.point[1])).hi;
    out.monotone[0] = lo[0] < hi[0] ? 1 : 0;
    out.monotone[1] = lo[1] < hi[1] ? 1 : 0;
  };
  BranchAndBoundOptions o;
  o.abs_tolerance = 0.0;
  o.rel_tolerance = 1e-15;
  const auto r = branch_and_bound_minimize(f, Eigen::Vector2d(1, 1), Eigen::Vector2d(2, 2), o);
  CHECK(r.upper == Approx(2.0));
  CHECK(r.lower <= 2.0);
  CHECK(calls <= 4);
}

TEST_CASE("the box budget ends the search with a valid bracket", "[branch_and_bound]") {
  BranchAndBoundOptions o;
  o.abs_tolerance = 0.0;
  o.rel_tolerance = 0.0;
  o.max_boxes = 50;
  const auto r = branch_and_bound_minimize(paraboloid(), Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1), o);
  CHECK(r.status == BranchAndBoundStatus::BudgetExhausted);
  CHECK(r.lower <= -1.0);
  CHECK(r.upper >= -1.0);
}
