#include "analysis/certificate/gain_conditions.hpp"
#include "model/validation.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include <fmt/format.h>

namespace sjacert {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Iteration caps of find_window.  Each loop ends by its tolerance long before its cap; the caps
// only bound the work for a non-finite or degenerate margin.
/// Golden section shrinks the bracket by 0.618 per step: 200 steps take any bracket of log c
/// below 1e-40 of its width, past every useful relative_tolerance.
constexpr int kMaxGoldenSectionSteps = 200;
/// Bisection halves the bracket: 400 halvings go below the ulp of any double end point.
constexpr int kMaxBisectionSteps = 400;
/// Decade steps from best_c to 1e-300 or 1e300: 600 decades cover the double range; 700 leaves
/// margin.
constexpr int kMaxDecadeSteps = 700;
/// The scan's range is extended by decades up to this scaling when the margin still grows at
/// its upper end.
constexpr double kMaxScanExtension = 1e300;

/// A concave margin f(c) on c ≥ 0 and what is known about it (see the header).
struct ConcaveMargin {
  std::function<double(double)> f;
  bool defined_at_zero = false;  ///< f(0) is meaningful (the W test)
  bool unbounded_above = false;  ///< f → +∞ as c → ∞ is known
  const char* test = "";         ///< the test's name, for messages
};

double spectral_norm(const Eigen::MatrixXd& M) {
  return M.size() == 0 ? 0.0 : M.jacobiSvd().singularValues()(0);
}

double min_eig(const Eigen::MatrixXd& W) {
  return W.size() == 0 ? 0.0
                       : Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(W, Eigen::EigenvaluesOnly).eigenvalues()(0);
}

/// The one interval where a concave margin is positive (see the header).
ScalingWindow find_window(const ConcaveMargin& margin, const KsConditionOptions& o) {
  const std::function<double(double)>& f = margin.f;
  const bool f0_defined = margin.defined_at_zero, unbounded = margin.unbounded_above;
  const char* test = margin.test;
  ScalingWindow w;
  const int N = std::max(3, o.scan_points);
  std::vector<double> cs(N), fs(N);
  const double l0 = std::log(o.scan_min), l1 = std::log(o.scan_max);
  for (int k = 0; k < N; ++k) {
    cs[k] = std::exp(l0 + (l1 - l0) * k / (N - 1));
    fs[k] = f(cs[k]);
  }
  int kb = static_cast<int>(std::max_element(fs.begin(), fs.end()) - fs.begin());
  // The max at the upper end of the scan: extend it (a concave margin increases up to its max).
  double c_hi_scan = cs[N - 1];
  while (kb == static_cast<int>(cs.size()) - 1 && !unbounded && c_hi_scan < kMaxScanExtension) {
    const double c = c_hi_scan * 10.0, v = f(c);
    cs.push_back(c);
    fs.push_back(v);
    c_hi_scan = c;
    if (v > fs[kb]) kb = static_cast<int>(cs.size()) - 1;
    else break;
  }
  // Golden section (in log c: a concave f is unimodal in any monotone reparametrization).
  double a = std::log(cs[std::max(0, kb - 1)]);
  double b = std::log(cs[std::min(static_cast<int>(cs.size()) - 1, kb + 1)]);
  if (kb == 0) a = std::log(o.scan_min) - std::log(10.0);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = f(std::exp(x1)), f2 = f(std::exp(x2));
  for (int it = 0; it < kMaxGoldenSectionSteps && (b - a) > o.relative_tolerance; ++it) {
    if (f1 < f2) {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + g * (b - a);
      f2 = f(std::exp(x2));
    } else {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - g * (b - a);
      f1 = f(std::exp(x1));
    }
  }
  w.best_c = std::exp(0.5 * (a + b));
  w.best_margin = f(w.best_c);
  if (fs[kb] > w.best_margin) {
    w.best_c = cs[kb];
    w.best_margin = fs[kb];
  }
  if (f0_defined && f(0.0) > w.best_margin) {
    w.best_c = 0.0;
    w.best_margin = f(0.0);
  }
  if (!(w.best_margin > 0.0)) {
    w.status = ScalingStatus::None;
    w.message = fmt::format(
        "no scaling c > 0 of k_s passes the {} test: its margin is concave in c and its maximum, {:.6g} at "
        "c = {:.6g}, is not positive",
        test, w.best_margin, w.best_c);
    return w;
  }
  // Lower end: a failing point below best_c, then bisection (keep the passing side).
  auto bisect = [&](double fail, double pass) {
    for (int it = 0; it < kMaxBisectionSteps && std::abs(pass - fail) > o.relative_tolerance * std::max(std::abs(pass), 1e-300);
         ++it) {
      const double mid = 0.5 * (fail + pass);
      (f(mid) > 0.0 ? pass : fail) = mid;
    }
    return pass;
  };
  if (w.best_c == 0.0) {
    w.c_lower = 0.0;
  } else {
    double lo = w.best_c;
    bool found = false;
    for (int it = 0; it < kMaxDecadeSteps && lo > 1e-300; ++it) {
      lo /= 10.0;
      if (!(f(lo) > 0.0)) {
        found = true;
        break;
      }
    }
    if (!found && f0_defined && !(f(0.0) > 0.0)) {
      lo = 0.0;
      found = true;
    }
    w.c_lower = found ? bisect(lo, w.best_c) : 0.0;
  }
  // Upper end.
  if (unbounded) {
    w.c_upper = kInf;
  } else {
    double hi = std::max(w.best_c, o.scan_min);
    bool found = false;
    for (int it = 0; it < kMaxDecadeSteps && hi < 1e300; ++it) {
      hi *= 10.0;
      if (!(f(hi) > 0.0)) {
        found = true;
        break;
      }
    }
    w.c_upper = found ? bisect(hi, std::max(w.best_c, hi / 10.0)) : kInf;
  }
  w.status = std::isinf(w.c_upper) ? ScalingStatus::Unbounded : ScalingStatus::Window;
  if (w.status == ScalingStatus::Unbounded)
    w.message = fmt::format("c*k_s passes the {} test for every c > {:.6g} (margin concave in c, unbounded above)",
                            test, w.c_lower);
  else
    w.message = fmt::format(
        "c*k_s passes the {} test exactly for c in ({:.6g}, {:.6g}) (one interval: the margin is concave in c; "
        "ends bisected to relative {:.0e}); best margin {:.6g} at c = {:.6g}",
        test, w.c_lower, w.c_upper, o.relative_tolerance, w.best_margin, w.best_c);
  return w;
}

}  // namespace

Eigen::MatrixXd ntilde2_matrix(const Eigen::MatrixXd& A, double gamma, const Eigen::VectorXd& k_s,
                               const Eigen::MatrixXd& S_inv, const Eigen::MatrixXd& T) {
  const int n = static_cast<int>(A.rows());
  const Eigen::VectorXd ks1 = (k_s.array() + 1.0).matrix();
  Eigen::MatrixXd M(n, 2 * n);
  ntilde2_entries<double>(
      n, gamma, 1.0, [&](int i, int j) { return A(i, j); }, [&](int i, int j) { return S_inv(i, j); },
      [&](int i, int j) { return T(i, j); }, ks1.data(), [&](int i, int j, double v) { M(i, j) = v; });
  return M;
}

Eigen::MatrixXd lyapunov_derivative_matrix(const Eigen::MatrixXd& M, double gamma, const Eigen::VectorXd& k_s) {
  const int n = static_cast<int>(M.rows());
  Eigen::MatrixXd W(2 * n, 2 * n);
  lyapunov_derivative_entries<double>(
      n, gamma, 1.0, 0.5, [&](int i, int j) { return M(i, j); }, k_s.data(),
      [&](int i, int j, double v) { W(i, j) = v; });
  return W;
}

void KsConditionOptions::validate() const {
  require_positive("", "scan_min", scan_min);
  require_positive("", "scan_max", scan_max);
  if (!(scan_max > scan_min)) fail_constraint("", "scan_max", scan_max, fmt::format("must exceed scan_min = {}", format_value(scan_min)));
  if (scan_points < 2) fail_constraint("", "scan_points", std::to_string(scan_points), "must be >= 2");
  require_positive("", "relative_tolerance", relative_tolerance);
}

KsConditionResult ks_condition(const Eigen::MatrixXd& A, double gamma, const Eigen::VectorXd& k_s,
                               const Eigen::MatrixXd& S_inv, const Eigen::MatrixXd& T,
                               const KsConditionOptions& options) {
  options.validate();
  KsConditionResult r;
  const Eigen::Index n = A.rows();
  r.M = ntilde2_matrix(A, gamma, k_s, S_inv, T);
  r.rho2 = spectral_norm(r.M);
  r.lambda0 = std::min(gamma, 1.0);
  r.lambda_min_ks = k_s.size() ? k_s.minCoeff() : 0.0;
  r.required = r.lambda_min_ks > 0.0 ? r.rho2 * r.rho2 / (4.0 * r.lambda_min_ks) : kInf;
  r.margin = r.lambda0 - r.required;
  r.passed = r.margin > 0.0;
  r.W = lyapunov_derivative_matrix(r.M, gamma, k_s);
  r.W_min_eig = min_eig(r.W);
  r.W_passed = r.W_min_eig > 0.0;

  if (!options.compute_scalings) {
    r.scaling.message = r.W_scaling.message = "not computed";
    return r;
  }
  // Scalings.  M(c) = [M_e, M_r0 − c·T̄k_s] and W(c) = W0 + c·G are affine in c.
  const Eigen::MatrixXd Tbar_ks = (T - Eigen::MatrixXd::Identity(n, n)) * k_s.asDiagonal();
  const Eigen::MatrixXd M0 = ntilde2_matrix(A, gamma, Eigen::VectorXd::Zero(n), S_inv, T);
  if (r.lambda_min_ks > 0.0) {
    auto phi = [&](double c) {
      Eigen::MatrixXd Mc = M0;
      Mc.rightCols(n) -= c * Tbar_ks;
      return 2.0 * std::sqrt(c * r.lambda_min_ks * r.lambda0) - spectral_norm(Mc);
    };
    r.scaling = find_window(
        {.f = phi, .defined_at_zero = false, .unbounded_above = Tbar_ks.cwiseAbs().maxCoeff() == 0.0, .test = "(46)"},
        options);
    // T̄ at rounding level (e.g. θ* = θ̂): the finite upper end is an artefact of roundoff.
    const double rounding = 64.0 * std::numeric_limits<double>::epsilon() * k_s.cwiseAbs().maxCoeff();
    if (r.scaling.status == ScalingStatus::Window && Tbar_ks.cwiseAbs().maxCoeff() <= rounding)
      r.scaling.message += fmt::format(
          "; the upper end only reflects T - I at rounding level (max |(T - I) k_s| = {:.2g}): for T = I exactly "
          "the window is unbounded",
          Tbar_ks.cwiseAbs().maxCoeff());
  } else {
    r.scaling.status = ScalingStatus::None;
    r.scaling.message = "lambda_min(k_s) <= 0: no scaling of k_s can satisfy (46)";
  }
  const Eigen::MatrixXd W0 = lyapunov_derivative_matrix(M0, gamma, Eigen::VectorXd::Zero(n));
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  const Eigen::MatrixXd Tks = T * k_s.asDiagonal();
  G.bottomRightCorner(n, n) = 0.5 * (Tks + Tks.transpose());
  const bool W_unbounded = gamma > 0.0 && min_eig(G.bottomRightCorner(n, n)) > 0.0;
  auto psi = [&](double c) { return min_eig(W0 + c * G); };
  r.W_scaling = find_window({.f = psi, .defined_at_zero = true, .unbounded_above = W_unbounded, .test = "W > 0"}, options);
  return r;
}

}  // namespace sjacert
