#pragma once
/// Descent over the vertices of a box, to find where a margin is small before a branch and
/// bound tries to prove it positive: each coordinate starts at the end where the margin (the
/// other coordinates at the centre) is smaller; then single flips that lower it are kept, for
/// at most `sweeps` sweeps.  About (2 + sweeps)·m + 1 point values.  The minors are
/// multilinear and ε, β_required and the Lyapunov margins are mostly worst at a vertex, so it
/// finds most counterexamples at the cost of a few boxes.  It proves nothing by itself: the
/// caller evaluates its result rigorously.

#include <Eigen/Dense>

namespace sjacert {

/// `value(const double* x)` is the point value of the margin (smaller is worse).
template <class Value>
Eigen::VectorXd descend_vertices(Value&& value, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, int sweeps = 3) {
  const Eigen::Index m = lo.size();
  const Eigen::VectorXd c = 0.5 * (lo + hi);
  Eigen::VectorXd x = c, v(m);
  for (Eigen::Index j = 0; j < m; ++j) {
    x(j) = lo(j);
    const double at_lo = value(x.data());
    x(j) = hi(j);
    const double at_hi = value(x.data());
    x(j) = c(j);
    v(j) = at_lo <= at_hi ? lo(j) : hi(j);
  }
  double best = value(v.data());
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    bool improved = false;
    for (Eigen::Index j = 0; j < m; ++j) {
      if (lo(j) == hi(j)) continue;
      const double keep = v(j);
      v(j) = keep == lo(j) ? hi(j) : lo(j);
      const double at = value(v.data());
      if (at < best) {
        best = at;
        improved = true;
      } else {
        v(j) = keep;
      }
    }
    if (!improved) break;
  }
  return v;
}

}  // namespace sjacert
