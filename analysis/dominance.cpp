#include "analysis/dominance.hpp"

#include <cassert>
#include <cmath>

#include <fmt/format.h>

namespace sjacert {

DominanceMargins dominance_margins(const Eigen::Ref<const Eigen::MatrixXd>& T, Eigen::Ref<Eigen::VectorXd> margins) {
  const Eigen::Index n = T.rows();
  assert(T.cols() == n && margins.size() == (n > 0 ? n - 1 : 0));
  DominanceMargins r;
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    double off = 0.0;
    for (Eigen::Index k = i + 1; k < n; ++k) off += std::abs(T(i, k));
    const double m = std::abs(T(i, i)) - off;
    margins(i) = m;
    if (i == 0 || m < r.epsilon) r.epsilon = m;
    if (i == 0 || m > r.Q) r.Q = m;
  }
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
