#include "analysis/certificate/dominance.hpp"

#include <cassert>
#include <cmath>

#include <fmt/format.h>

#include "solvers/ldu_recurrence.hpp"

namespace sjacert {

namespace {

/// Doubles for dominance_recurrence (solvers/ldu_recurrence.hpp); min and max propagate NaN.
struct PointArithmetic {
  using S = double;
  static double constant(double x) { return x; }
  static double abs(double a) { return std::abs(a); }
  static double add(double a, double b) { return a + b; }
  static double sub(double a, double b) { return a - b; }
  static double min(double a, double b) { return std::isnan(b) || b < a ? b : a; }
  static double max(double a, double b) { return std::isnan(b) || b > a ? b : a; }
};

struct MarginStore {
  const Eigen::Ref<const Eigen::MatrixXd>& t;
  Eigen::Ref<Eigen::VectorXd>& margins;
  DominanceMargins& result;
  double T(int i, int k) const { return t(i, k); }
  double& margin(int i) { return margins(i); }
  double& epsilon() { return result.epsilon; }
  double& Q() { return result.Q; }
};

}  // namespace

DominanceMargins dominance_margins(const Eigen::Ref<const Eigen::MatrixXd>& T, Eigen::Ref<Eigen::VectorXd> margins) {
  const Eigen::Index n = T.rows();
  assert(T.cols() == n && margins.size() == (n > 0 ? n - 1 : 0));
  DominanceMargins r;
  MarginStore store{T, margins, r};
  dominance_recurrence(PointArithmetic{}, store, static_cast<int>(n));
  return r;
}

DominanceResult diagonal_dominance(const Eigen::MatrixXd& T) {
  DominanceResult r;
  const Eigen::Index n = T.rows();
  r.margins.resize(n > 0 ? n - 1 : 0);
  const DominanceMargins dm = dominance_margins(T, r.margins);
  r.epsilon = dm.epsilon;
  r.Q = dm.Q;
  if (r.margins.size() > 0) r.margins.minCoeff(&r.weakest_row);
  r.status = r.epsilon > 0.0 ? DominanceStatus::Dominant : DominanceStatus::NotDominant;
  if (r.margins.size() == 0)
    r.message = "n = 1: no off-diagonal entries, epsilon = Q = 1";
  else if (r.passed())
    r.message = fmt::format("T is diagonally dominant: epsilon = {:.6g} (row {}), Q = {:.6g}", r.epsilon,
                            r.weakest_row + 1, r.Q);
  else
    r.message = fmt::format("T is not diagonally dominant: margin of row {} is {:.6g} <= 0",
                            r.weakest_row + 1, r.epsilon);
  return r;
}

}  // namespace sjacert
