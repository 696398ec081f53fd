#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <string>

#include <unistd.h>

#include "solvers/least_squares.hpp"
#include "solvers/random_stream.hpp"

using namespace sjacert;

namespace {

/// f_i = y_i − Σ_k c_k(x_i) p_k with an analytic Jacobian: a linear model, one block.
class LinearModel final : public ResidualFunction {
 public:
  LinearModel(Eigen::MatrixXd X, Eigen::VectorXd y) : X_(std::move(X)), y_(std::move(y)), sizes_{int(X_.cols())} {}
  int residual_count() const override { return int(X_.rows()); }
  const std::vector<int>& parameter_block_sizes() const override { return sizes_; }
  bool evaluate(const double* const* p, double* r, double** J) const override {
    const Eigen::Map<const Eigen::VectorXd> theta(p[0], X_.cols());
    Eigen::Map<Eigen::VectorXd>(r, X_.rows()) = y_ - X_ * theta;
    if (J && J[0])
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(J[0], X_.rows(), X_.cols()) = -X_;
    return true;
  }
 private:
  Eigen::MatrixXd X_;
  Eigen::VectorXd y_;
  std::vector<int> sizes_;
};

LeastSquaresProblem linear_problem(const Eigen::MatrixXd& X, const Eigen::VectorXd& y) {
  LeastSquaresProblem p;
  p.parameters.push_back({"p", std::vector<double>(std::size_t(X.cols()), 0.5), {}, {}, ParameterFreedom::Free});
  p.residuals.push_back({std::make_shared<LinearModel>(X, y), {0}, RobustLoss::None, 1.0});
  return p;
}

Eigen::MatrixXd random_matrix(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed) {
  RandomStream rng(seed, 0);
  Eigen::MatrixXd M(rows, cols);
  for (Eigen::Index i = 0; i < M.size(); ++i) M.data()[i] = rng.standard_normal();
  return M;
}

/// A linear model whose Jacobian is NaN away from its start: Ceres's linear solver then fails
/// at every step, which it reports through glog.
class BrokenJacobian final : public ResidualFunction {
 public:
  int residual_count() const override { return 3; }
  const std::vector<int>& parameter_block_sizes() const override { return sizes_; }
  bool evaluate(const double* const* p, double* r, double** J) const override {
    for (int i = 0; i < 3; ++i) r[i] = p[0][0] - i;
    if (J && J[0])
      for (int i = 0; i < 3; ++i) J[0][i] = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
 private:
  std::vector<int> sizes_{1};
};

/// What `run` writes to the process's stderr (file descriptor 2, where glog writes).
template <class F>
std::string captured_stderr(F run) {
  std::fflush(stderr);
  const int saved = dup(2);
  std::FILE* capture = std::tmpfile();
  REQUIRE(capture);
  dup2(fileno(capture), 2);
  run();
  std::fflush(stderr);
  dup2(saved, 2);
  close(saved);
  std::rewind(capture);
  std::string text;
  for (int c = std::fgetc(capture); c != EOF; c = std::fgetc(capture)) text += static_cast<char>(c);
  std::fclose(capture);
  return text;
}

}  // namespace

TEST_CASE("the solver prints nothing, and its messages carry no address and no nan", "[least_squares]") {
  LeastSquaresProblem p;
  p.parameters.push_back({"theta", {1.0}, {}, {}, ParameterFreedom::Free});
  p.residuals.push_back({std::make_shared<BrokenJacobian>(), {0}, RobustLoss::None, 1.0});
  LeastSquaresResult r;
  const std::string err = captured_stderr([&] { r = solve_least_squares(p); });
  CHECK(err.empty());
  CHECK(r.summary.termination != LeastSquaresTermination::Converged);
  CHECK_THAT(r.summary.message, !Catch::Contains("0x") && !Catch::Contains("nan") && !Catch::Contains("\n"));

  // An initial value Ceres would refuse: a status of our own naming the block, and residuals
  // of the right size for the caller to read.
  LeastSquaresProblem bad = linear_problem(random_matrix(4, 2, 7), random_matrix(4, 1, 8));
  bad.parameters[0].values[1] = std::numeric_limits<double>::quiet_NaN();
  const LeastSquaresResult b = solve_least_squares(bad);
  CHECK(b.summary.termination == LeastSquaresTermination::Failure);
  CHECK(b.summary.message == "the initial value of p[1] is not finite");
  REQUIRE(b.residuals.size() == 1);
  CHECK(b.residuals[0].size() == 4);
  bad.parameters[0].values[1] = -2.0;
  bad.parameters[0].lower = {0.0, 0.0};
  CHECK_THAT(solve_least_squares(bad).summary.message, Catch::Contains("p[1] lies outside its bounds [0, inf]"));
}

TEST_CASE("the Jacobian at the solution is the model's, one column per coordinate", "[least_squares]") {
  const Eigen::MatrixXd X = random_matrix(12, 3, 9);
  const LeastSquaresResult r = solve_least_squares(linear_problem(X, random_matrix(12, 1, 10)));
  REQUIRE(r.jacobian.rows() == 12);
  REQUIRE(r.jacobian.cols() == 3);
  CHECK((r.jacobian + X).norm() < 1e-14 * X.norm());  // f = y − X p
}

TEST_CASE("linear least squares: solution and (X^T X)^-1 against a QR solve", "[least_squares]") {
  const Eigen::MatrixXd X = random_matrix(30, 3, 1);
  const Eigen::VectorXd y = random_matrix(30, 1, 2);
  const LeastSquaresResult r = solve_least_squares(linear_problem(X, y));
  REQUIRE(r.summary.termination == LeastSquaresTermination::Converged);
  INFO(r.summary.message << " after " << r.summary.iterations);
  const Eigen::VectorXd expected = X.colPivHouseholderQr().solve(y);
  // The cost resolves its minimum to about √ε relative (its excess is quadratic in the error).
  for (int k = 0; k < 3; ++k) CHECK(r.values[0][std::size_t(k)] == Approx(expected(k)).epsilon(1e-7));
  const Eigen::MatrixXd cov = (X.transpose() * X).inverse();
  CHECK(r.covariance_status == CovarianceStatus::FullRank);
  CHECK((r.covariance - cov).norm() < 1e-10 * cov.norm());
  CHECK(r.identifiability.rank == 3);
  CHECK(r.identifiability.null_space.cols() == 0);
  // The residual reported is y − X p at the solution.
  CHECK((r.residuals[0] - (y - X * expected)).norm() < 1e-7 * y.norm());
}

TEST_CASE("a rank-deficient model is reported with its null space, not fatal", "[least_squares]") {
  // Columns 0 and 1 enter only through their sum (scaled 1 : 2 with c1 = 2 c0), column 2 is free.
  Eigen::MatrixXd X = random_matrix(25, 3, 3);
  X.col(1) = 2.0 * X.col(0);
  const Eigen::VectorXd y = random_matrix(25, 1, 4);
  const LeastSquaresResult r = solve_least_squares(linear_problem(X, y));
  CHECK(r.identifiability.rank == 2);
  REQUIRE(r.identifiability.null_space.cols() == 1);
  // X d = 0 for d ∝ (2, −1, 0).
  const Eigen::Vector3d d = r.identifiability.null_space.col(0);
  CHECK((X * d).norm() < 1e-10);
  CHECK(std::fabs(d(2)) < 1e-10);
  CHECK_FALSE(r.identifiability.identifiable(0));
  CHECK_FALSE(r.identifiability.identifiable(1));
  CHECK(r.identifiability.identifiable(2));
  CHECK(r.covariance_status == CovarianceStatus::RankDeficient);
  // On the identifiable coordinate the pseudo-inverse gives the variance of the reduced model.
  Eigen::MatrixXd Xr(25, 2);
  Xr << X.col(0), X.col(2);
  const Eigen::Matrix2d cov_r = (Xr.transpose() * Xr).inverse();
  CHECK(r.covariance(2, 2) == Approx(cov_r(1, 1)).epsilon(1e-9));
}

TEST_CASE("held blocks stay put and bounds are respected", "[least_squares]") {
  // y = 2 − 3 x: the unconstrained slope is −3; with p1 ≥ 0 it stops at the bound.
  Eigen::MatrixXd X(5, 2);
  Eigen::VectorXd y(5);
  for (int i = 0; i < 5; ++i) {
    X(i, 0) = 1.0;
    X(i, 1) = i;
    y(i) = 2.0 - 3.0 * i;
  }
  LeastSquaresProblem p = linear_problem(X, y);
  p.parameters[0].lower = {-INFINITY, 0.0};
  const LeastSquaresResult r = solve_least_squares(p);
  CHECK(r.values[0][1] == Approx(0.0).margin(1e-12));
  REQUIRE(r.at_bound.size() == 1);
  CHECK(r.at_bound[0] == 1);

  LeastSquaresProblem held = linear_problem(X, y);
  held.parameters[0].freedom = ParameterFreedom::Held;
  held.parameters.push_back({"q", {1.0}, {}, {}, ParameterFreedom::Free});
  // a second block on its own residual: q → 4
  Eigen::MatrixXd one = Eigen::MatrixXd::Ones(1, 1);
  held.residuals.push_back({std::make_shared<LinearModel>(one, Eigen::VectorXd::Constant(1, 4.0)), {1}, RobustLoss::None, 1.0});
  const LeastSquaresResult h = solve_least_squares(held);
  CHECK(h.values[0] == std::vector<double>{0.5, 0.5});
  CHECK(h.values[1][0] == Approx(4.0).epsilon(1e-12));
  CHECK(h.identifiability.free_coordinates == 1);
  CHECK(h.covariance(0, 0) == 0.0);
  CHECK(h.covariance(2, 2) == Approx(1.0).epsilon(1e-12));
}

TEST_CASE("loss derivatives are Huber's and Cauchy's formulas", "[least_squares]") {
  const double a = 0.7;
  for (double s : {0.01, 0.3, 0.49, 2.0, 50.0}) {
    const auto h = robust_loss_derivatives(RobustLoss::Huber, a, s);
    if (s <= a * a) {
      CHECK(h[0] == Approx(s));
      CHECK(h[1] == Approx(1.0));
    } else {
      CHECK(h[0] == Approx(2 * a * std::sqrt(s) - a * a));
      CHECK(h[1] == Approx(a / std::sqrt(s)));
    }
    const auto c = robust_loss_derivatives(RobustLoss::Cauchy, a, s);
    CHECK(c[0] == Approx(a * a * std::log1p(s / (a * a))));
    CHECK(c[1] == Approx(1.0 / (1.0 + s / (a * a))));
    CHECK(c[2] == Approx(-1.0 / (a * a * (1.0 + s / (a * a)) * (1.0 + s / (a * a)))));
    const auto n = robust_loss_derivatives(RobustLoss::None, a, s);
    CHECK(n == std::array<double, 3>{s, 1.0, 0.0});
  }
}

TEST_CASE("options name the field that is invalid", "[least_squares]") {
  LeastSquaresOptions o;
  CHECK_FALSE(o.invalid_reason());
  o.function_tolerance = -1.0;
  REQUIRE(o.invalid_reason());
  CHECK_THAT(*o.invalid_reason(), Catch::Contains("function_tolerance = -1"));
}

TEST_CASE("Box-Muller normals: moments and Kolmogorov-Smirnov against the normal CDF", "[random_stream]") {
  RandomStream rng(11, 3);
  const int N = 20000;
  std::vector<double> z(N);
  double sum = 0.0, sum2 = 0.0, sum4 = 0.0;
  for (double& x : z) {
    x = rng.standard_normal();
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
  }
  // Mean within 5 standard errors; variance 1 and fourth moment 3 within 5 of theirs.
  CHECK(std::fabs(sum / N) < 5.0 / std::sqrt(N));
  CHECK(std::fabs(sum2 / N - 1.0) < 5.0 * std::sqrt(2.0 / N));
  CHECK(std::fabs(sum4 / N - 3.0) < 5.0 * std::sqrt(96.0 / N));
  std::sort(z.begin(), z.end());
  double d = 0.0;
  for (int i = 0; i < N; ++i) {
    const double F = 0.5 * std::erfc(-z[std::size_t(i)] / std::sqrt(2.0));
    d = std::max({d, std::fabs(F - double(i) / N), std::fabs(F - double(i + 1) / N)});
  }
  CHECK(d < 1.95 / std::sqrt(N));  // the 0.1 % critical value of the KS statistic
}
