// Branch and bound on functions whose minimum is known in closed form.
#include <catch2/catch.hpp>

#include <array>
#include <random>
#include <stdexcept>
#include <vector>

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

namespace {
/// f(x) = min(g(x), h(x)) on [0, 1]^d with g(x) = c + Σ a_j x_j (linear) and
/// h(x) = b + Σ q_j (x_j − 1/2)² (non-monotone): min f = min(c + Σ min(a_j, 0), b) in closed
/// form.  The bounder judges monotonicity from the components not proven above
/// relevant_below, and reports the smear w_j·|∂|, as the certificate's bounders do.
struct MinOfTwo {
  std::vector<double> a, q;
  double c = 0.0, b = 0.0;
  double exact_minimum() const {
    double g = c;
    for (double aj : a) g += std::min(aj, 0.0);
    return std::min(g, b);
  }
  double at(const double* x) const {
    Interval g(c), h(b);
    for (std::size_t j = 0; j < a.size(); ++j) {
      g += Interval(a[j]) * Interval(x[j]);
      h += Interval(q[j]) * sqr(Interval(x[j]) - Interval(0.5));
    }
    return min(g, h).hi;
  }
  void operator()(const double* lo, const double* hi, BoxBound& out) const {
    Interval g(c), h(b);
    for (std::size_t j = 0; j < a.size(); ++j) {
      g += Interval(a[j]) * Interval(lo[j], hi[j]);
      h += Interval(q[j]) * sqr(Interval(lo[j], hi[j]) - Interval(0.5));
    }
    out.lower = std::min(g.lo, h.lo);
    const bool g_matters = !(g.lo > out.relevant_below), h_matters = !(h.lo > out.relevant_below);
    for (std::size_t j = 0; j < a.size(); ++j) {
      const bool g_up = a[j] >= 0.0, g_down = a[j] <= 0.0;
      const bool h_up = lo[j] >= 0.5, h_down = hi[j] <= 0.5;
      const bool up = (!g_matters || g_up) && (!h_matters || h_up);
      const bool down = (!g_matters || g_down) && (!h_matters || h_down);
      out.monotone[j] = (g_matters || h_matters) ? (up ? 1 : down ? -1 : 0) : 0;
      const double slope = std::max(g_matters ? std::fabs(a[j]) : 0.0,
                                    h_matters ? q[j] * std::max(std::fabs(lo[j] - 0.5), std::fabs(hi[j] - 0.5)) : 0.0);
      out.influence[j] = (hi[j] - lo[j]) * slope;
    }
    out.upper = at(out.point.data());
  }
};
}  // namespace

TEST_CASE("components proven above the threshold do not block monotonicity, and the smear split is sound",
          "[branch_and_bound]") {
  // Second method: the closed-form minimum.  Dimensions up to the capacity of 32, d = 1 included.
  std::mt19937_64 gen(2026);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 60; ++trial) {
    const int d = std::array<int, 6>{1, 2, 3, 8, 20, 32}[static_cast<std::size_t>(trial % 6)];
    MinOfTwo f;
    for (int j = 0; j < d; ++j) {
      f.a.push_back(u(gen));
      f.q.push_back(1.0 + u(gen));
    }
    f.c = u(gen);
    f.b = f.c + 2.0 * u(gen);  // sometimes h holds the minimum, sometimes g
    const double exact = f.exact_minimum();
    const Eigen::VectorXd lo = Eigen::VectorXd::Zero(d), hi = Eigen::VectorXd::Ones(d);
    INFO("trial " << trial << ", d = " << d << ", exact minimum " << exact);
    for (double offset : {-0.05, 0.05}) {
      BranchAndBoundOptions o;
      o.threshold = exact + offset;
      const BranchAndBoundResult r = branch_and_bound_minimize(std::cref(f), lo, hi, o);
      if (offset < 0.0) {
        CHECK(r.status == BranchAndBoundStatus::Proved);
      } else {
        REQUIRE(r.status == BranchAndBoundStatus::Counterexample);
        CHECK(f.at(r.point.data()) <= o.threshold);
        CHECK(((r.point.array() >= 0.0) && (r.point.array() <= 1.0)).all());
      }
    }
    BranchAndBoundOptions o;
    o.abs_tolerance = 1e-9;
    o.rel_tolerance = 0.0;
    const BranchAndBoundResult r = branch_and_bound_minimize(std::cref(f), lo, hi, o);
    REQUIRE(r.status == BranchAndBoundStatus::Converged);
    CHECK(r.lower <= exact + 1e-12);
    CHECK(r.upper >= exact - 1e-12);
    CHECK(r.upper - r.lower <= 1e-9 + 1e-12);
  }
}

TEST_CASE("more than 32 dimensions is refused", "[branch_and_bound]") {
  BoxBounder f = [](const double*, const double*, BoxBound& out) { out.lower = out.upper = 0.0; };
  CHECK_THROWS_AS(branch_and_bound_minimize(f, Eigen::VectorXd::Zero(33), Eigen::VectorXd::Ones(33)),
                  std::invalid_argument);
}

TEST_CASE("the result does not depend on the number of workers bounding a round", "[branch_and_bound]") {
  // Second method: the same search on one worker.  Decisions and minimisations, d = 1 to 20.
  std::mt19937_64 gen(2027);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 24; ++trial) {
    const int d = std::array<int, 4>{1, 3, 8, 20}[static_cast<std::size_t>(trial % 4)];
    MinOfTwo f;
    for (int j = 0; j < d; ++j) {
      f.a.push_back(u(gen));
      f.q.push_back(1.0 + u(gen));
    }
    f.c = u(gen);
    f.b = f.c + 2.0 * u(gen);
    const Eigen::VectorXd lo = Eigen::VectorXd::Zero(d), hi = Eigen::VectorXd::Ones(d);
    BranchAndBoundOptions o;
    if (trial % 2 == 0) {
      o.threshold = f.exact_minimum() + (trial % 4 == 0 ? -0.05 : 0.05);
    } else {
      o.abs_tolerance = 1e-9;
      o.rel_tolerance = 0.0;
    }
    o.threads = 1;
    const BranchAndBoundResult one = branch_and_bound_minimize(std::cref(f), lo, hi, o);
    for (int threads : {2, 3}) {
      o.threads = threads;
      const std::vector<BoxBounder> workers(static_cast<std::size_t>(threads), std::cref(f));
      const BranchAndBoundResult many = branch_and_bound_minimize(workers, lo, hi, o);
      INFO("trial " << trial << ", d = " << d << ", threads = " << threads);
      CHECK(many.status == one.status);
      CHECK(many.lower == one.lower);
      CHECK(many.upper == one.upper);
      CHECK(many.boxes == one.boxes);
      CHECK(many.point == one.point);
    }
  }
}
