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
/// h(x) = b + Σ q_j (x_j − z_j)² (non-monotone; z_j = 1/2 unless z is given): min f =
/// min(c + Σ min(a_j, 0), b) in closed form.  The bounder judges monotonicity from the components not proven above
/// relevant_below, and reports the smear w_j·|∂|, as the certificate's bounders do.
struct MinOfTwo {
  std::vector<double> a, q, z;
  double c = 0.0, b = 0.0;
  /// The bounder's lower bound is lowered by slack × the box's widest side (still a bound, and
  /// one that needs splitting to prove what the exact enclosure proves at once).
  double slack = 0.0;
  double centre(std::size_t j) const { return z.empty() ? 0.5 : z[j]; }
  double exact_minimum() const {
    double g = c;
    for (double aj : a) g += std::min(aj, 0.0);
    return std::min(g, b);
  }
  /// The minimum over the box lo ≤ x ≤ hi (inside [0, 1]^d): g at the corner its signs choose,
  /// h at the point of the box nearest to z.
  double exact_minimum(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) const {
    double g = c, h = b;
    for (std::size_t j = 0; j < a.size(); ++j) {
      const auto k = static_cast<Eigen::Index>(j);
      g += std::min(a[j] * lo(k), a[j] * hi(k));
      const double gap = std::max({lo(k) - centre(j), centre(j) - hi(k), 0.0});
      h += q[j] * gap * gap;
    }
    return std::min(g, h);
  }
  double at(const double* x) const {
    Interval g(c), h(b);
    for (std::size_t j = 0; j < a.size(); ++j) {
      g += Interval(a[j]) * Interval(x[j]);
      h += Interval(q[j]) * sqr(Interval(x[j]) - Interval(centre(j)));
    }
    return min(g, h).hi;
  }
  void operator()(const double* lo, const double* hi, BoxBound& out) const {
    Interval g(c), h(b);
    for (std::size_t j = 0; j < a.size(); ++j) {
      g += Interval(a[j]) * Interval(lo[j], hi[j]);
      h += Interval(q[j]) * sqr(Interval(lo[j], hi[j]) - Interval(centre(j)));
    }
    double widest = 0.0;
    for (std::size_t j = 0; j < a.size(); ++j) widest = std::max(widest, hi[j] - lo[j]);
    out.lower = (Interval(std::min(g.lo, h.lo)) - Interval(slack) * Interval(widest)).lo;
    const bool g_matters = !(g.lo > out.relevant_below), h_matters = !(h.lo > out.relevant_below);
    for (std::size_t j = 0; j < a.size(); ++j) {
      const bool g_up = a[j] >= 0.0, g_down = a[j] <= 0.0;
      const bool h_up = lo[j] >= centre(j), h_down = hi[j] <= centre(j);
      const bool up = (!g_matters || g_up) && (!h_matters || h_up);
      const bool down = (!g_matters || g_down) && (!h_matters || h_down);
      out.monotone[j] = (g_matters || h_matters) ? (up ? 1 : down ? -1 : 0) : 0;
      const double slope = std::max(g_matters ? std::fabs(a[j]) : 0.0,
                                    h_matters ? q[j] * std::max(std::fabs(lo[j] - centre(j)), std::fabs(hi[j] - centre(j))) : 0.0);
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

TEST_CASE("a decision warm-started from what a larger box's decision left open agrees with the sub-box's exact minimum",
          "[branch_and_bound]") {
  // Second method: the closed-form minimum over the sub-box.  The larger box's decision runs out
  // of a small budget; the sub-box's decision starts from its open boxes (full extents: the
  // linear component is monotone, so most boxes were reduced to faces that the sub-box does not
  // contain) and must refute exactly when the sub-box holds a point at or below the threshold.
  // h's centre z lies off the box centres the first boxes are evaluated at.
  std::mt19937_64 gen(2028);
  std::uniform_real_distribution<double> u(-1.0, 1.0), w(0.0, 1.0);
  int warm_refuted = 0, warm_proved = 0;
  // (The proofs come from d <= 3, where the slack makes a proof take more than the budgets.)
  for (int trial = 0; trial < 80; ++trial) {
    const int d = std::array<int, 5>{1, 2, 3, 8, 20}[static_cast<std::size_t>(trial % 5)];
    MinOfTwo f;
    for (int j = 0; j < d; ++j) {
      f.a.push_back(u(gen));
      f.q.push_back(1.0 + u(gen));
      f.z.push_back(0.2 + 0.6 * w(gen));
    }
    f.c = u(gen);
    f.b = f.c - 0.5 * w(gen);  // h holds the minimum near z
    if (d <= 3) f.slack = 0.5;  // else the root's enclosure is exact: a proof in one box
    const Eigen::VectorXd root_lo = Eigen::VectorXd::Zero(d), root_hi = Eigen::VectorXd::Ones(d);
    Eigen::VectorXd lo(d), hi(d);
    for (int j = 0; j < d; ++j) {
      lo(j) = trial % 3 == 0 ? 0.0 : 0.45 * w(gen);  // sometimes sharing the root's lower faces
      hi(j) = 1.0 - 0.45 * w(gen);
    }
    const double exact = f.exact_minimum(lo, hi);
    for (double offset : {-0.05, 0.05}) {
      // Below the root's minimum (both boxes true, as below p*), or above the sub-box's.
      BranchAndBoundOptions o;
      o.threshold = offset < 0.0 ? f.exact_minimum(root_lo, root_hi) + offset : exact + offset;
      o.keep_open = true;
      for (long budget : {1L, 3L, 10L, 40L}) {
        o.max_boxes = budget;
        o.warm_start = nullptr;
        const BranchAndBoundResult first = branch_and_bound_minimize(std::cref(f), root_lo, root_hi, o);
        INFO("trial " << trial << ", d = " << d << ", offset " << offset << ", budget " << budget);
        if (first.status != BranchAndBoundStatus::BudgetExhausted) continue;
        REQUIRE(first.open);
        CHECK(first.open->count() > 0);
        CHECK(first.open->proven_lower > o.threshold);
        o.max_boxes = 2'000'000;
        o.warm_start = first.open.get();
        const BranchAndBoundResult warm = branch_and_bound_minimize(std::cref(f), lo, hi, o);
        CHECK(warm.warm_started);
        CHECK(warm.seeds <= first.open->count());
        if (offset < 0.0) {
          CHECK(warm.status == BranchAndBoundStatus::Proved);
          CHECK(warm.lower > o.threshold);
          ++warm_proved;
        } else {
          REQUIRE(warm.status == BranchAndBoundStatus::Counterexample);
          CHECK(f.at(warm.point.data()) <= o.threshold);
          CHECK(((warm.point.array() >= lo.array()) && (warm.point.array() <= hi.array())).all());
          ++warm_refuted;
        }
        // A larger threshold, or a box the first root does not contain, is decided from scratch.
        BranchAndBoundOptions higher = o;
        higher.threshold = o.threshold + 0.01;
        CHECK_FALSE(branch_and_bound_minimize(std::cref(f), lo, hi, higher).warm_started);
        Eigen::VectorXd outside = hi;
        outside(0) = 1.5;
        CHECK_FALSE(branch_and_bound_minimize(std::cref(f), lo, outside, o).warm_started);
      }
    }
  }
  CHECK(warm_refuted > 20);
  CHECK(warm_proved > 20);
}

TEST_CASE("a warm start restores the boxes reduced to faces to the boxes they were reduced from", "[branch_and_bound]") {
  // f = h(x_1, x_2) on [0, 1]³ (g never matters): monotone in x_0, so every box is reduced to
  // its face x_0 = 0.  The sub-box x_0 ≥ 0.3 holds h's minimum too, and the decision above that
  // minimum must refute there: starting from the faces themselves, which the sub-box does not
  // meet, it would "prove" the false bound.
  MinOfTwo f;
  f.a = {0.0, 0.0, 0.0};
  f.q = {0.0, 1.3, 0.8};
  f.z = {0.0, 0.37, 0.61};
  f.c = 10.0;
  f.b = -0.4;
  f.slack = 0.5;
  const Eigen::VectorXd root_lo = Eigen::Vector3d::Zero(), root_hi = Eigen::Vector3d::Ones();
  const Eigen::VectorXd lo = Eigen::Vector3d(0.3, 0.0, 0.0), hi = Eigen::Vector3d::Ones();
  BranchAndBoundOptions o;
  o.threshold = f.exact_minimum(lo, hi) + 0.01;
  o.keep_open = true;
  int exhausted = 0;
  for (long budget : {1L, 2L, 5L, 10L, 20L}) {
    o.max_boxes = budget;
    o.warm_start = nullptr;
    const BranchAndBoundResult first = branch_and_bound_minimize(std::cref(f), root_lo, root_hi, o);
    INFO("budget " << budget);
    if (first.status != BranchAndBoundStatus::BudgetExhausted) continue;
    ++exhausted;
    REQUIRE(first.open);
    // Every open box is a full extent: x_0 spans [0, 1].
    for (long b = 0; b < first.open->count(); ++b) {
      CHECK(first.open->boxes[static_cast<std::size_t>(6 * b)] == 0.0);
      CHECK(first.open->boxes[static_cast<std::size_t>(6 * b + 3)] == 1.0);
    }
    o.max_boxes = 100'000;
    o.warm_start = first.open.get();
    const BranchAndBoundResult warm = branch_and_bound_minimize(std::cref(f), lo, hi, o);
    CHECK(warm.warm_started);
    REQUIRE(warm.status == BranchAndBoundStatus::Counterexample);
    CHECK(f.at(warm.point.data()) <= o.threshold);
    CHECK(warm.point(0) >= 0.3);
  }
  CHECK(exhausted >= 3);
}
