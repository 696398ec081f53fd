// The NLopt wrapper: finds known minima, keeps stopping criteria, rethrows the objective's own
// exception type.
#include <stdexcept>

#include <catch2/catch.hpp>

#include "solvers/global_minimize.hpp"

using namespace sjacert;

namespace {
struct CustomError : std::runtime_error {
  CustomError() : std::runtime_error("custom") {}
};
}  // namespace

TEST_CASE("DIRECT-L plus polish finds the global minimum of a multimodal function", "[global_minimize]") {
  // Two wells; the deeper one at x = (0.7, −0.4) with value −2.
  auto f = [](const Eigen::Ref<const Eigen::VectorXd>& x) {
    const double a = (x - Eigen::Vector2d(-0.5, 0.5)).squaredNorm();
    const double b = (x - Eigen::Vector2d(0.7, -0.4)).squaredNorm();
    return -std::exp(-10 * a) - 2.0 * std::exp(-10 * b);
  };
  int calls = 0;
  auto counted = [&](const Eigen::Ref<const Eigen::VectorXd>& x) {
    ++calls;
    return f(x);
  };
  const GlobalMinimizeOptions o;
  const auto r = global_minimize(counted, Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1), o);
  CHECK(r.status != GlobalMinimizeStatus::Failed);
  CHECK(r.f == Approx(-2.0).epsilon(1e-6));
  CHECK(r.x(0) == Approx(0.7).margin(1e-4));
  CHECK(r.x(1) == Approx(-0.4).margin(1e-4));
  // The reported count is the objective's, and the budgets bound it (NLopt sets none itself).
  CHECK(r.evaluations == calls);
  CHECK(calls <= o.global_max_evaluations + o.local_max_evaluations);
}

TEST_CASE("the minimum on the boundary of the box is found", "[global_minimize]") {
  auto f = [](const Eigen::Ref<const Eigen::VectorXd>& x) { return x.sum(); };
  const auto r = global_minimize(f, Eigen::Vector3d(0, 1, 2), Eigen::Vector3d(1, 2, 3));
  CHECK(r.f == Approx(3.0).epsilon(1e-9));
}

TEST_CASE("zero-width sides are fixed, a point box is evaluated once", "[global_minimize]") {
  auto f = [](const Eigen::Ref<const Eigen::VectorXd>& x) { return (x(0) - 0.2) * (x(0) - 0.2) + x(1); };
  const auto r = global_minimize(f, Eigen::Vector2d(-1, 5), Eigen::Vector2d(1, 5));
  CHECK(r.x(1) == 5.0);
  CHECK(r.x(0) == Approx(0.2).margin(1e-5));
  const auto p = global_minimize(f, Eigen::Vector2d(1, 5), Eigen::Vector2d(1, 5));
  CHECK(p.evaluations == 1);
  CHECK(p.f == Approx(5.64));
}

TEST_CASE("an exception thrown by the objective is rethrown with its own type", "[global_minimize]") {
  int calls = 0;
  auto f = [&](const Eigen::Ref<const Eigen::VectorXd>& x) -> double {
    if (++calls == 10) throw CustomError();
    return x.squaredNorm();
  };
  CHECK_THROWS_AS(global_minimize(f, Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1)), CustomError);
}

TEST_CASE("MLSL is available as the global phase", "[global_minimize]") {
  auto f = [](const Eigen::Ref<const Eigen::VectorXd>& x) { return (x.array() - 0.25).square().sum(); };
  GlobalMinimizeOptions o;
  o.global = GlobalAlgorithm::MlslLds;
  o.global_max_evaluations = 2000;
  const auto r = global_minimize(f, Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1), o);
  CHECK(r.f == Approx(0.0).margin(1e-10));
}
