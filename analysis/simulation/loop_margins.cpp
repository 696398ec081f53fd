#include "analysis/simulation/loop_margins.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include <fmt/format.h>

#include "model/allocation.hpp"
#include "model/validation.hpp"
#include "solvers/parallel_for.hpp"

namespace sjacert {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
/// Relative headroom of a norm bound over a computed singular value (whose rounding error is a
/// few ulps of the norm).
constexpr double kNormBoundHeadroom = 1e-9;
using Complex = std::complex<double>;

/// l_j(jω) = 1/S_jj − 1 and S = (I + L)⁻¹ at one frequency.
struct Response {
  Eigen::MatrixXcd S;
  Eigen::VectorXcd l;
};

Eigen::MatrixXcd loop_transfer_with(const Scenario& s, const Eigen::MatrixXcd& gain, double omega);

/// `gain` is loop_gain(s, λ) of the point.
Response response(const Scenario& s, const Eigen::MatrixXcd& gain, double omega) {
  const Eigen::MatrixXcd L = loop_transfer_with(s, gain, omega);
  const Eigen::Index m = L.rows();
  Response r;
  r.S = (Eigen::MatrixXcd::Identity(m, m) + L).partialPivLu().inverse();
  r.l.resize(m);
  for (Eigen::Index j = 0; j < m; ++j) r.l(j) = 1.0 / r.S(j, j) - 1.0;
  return r;
}

/// The root of f on [a, b] (f(a), f(b) of opposite signs), bisected in log ω.
template <class F>
double bisect_log(F f, double a, double b) {
  double fa = f(a);
  for (int it = 0; it < 60; ++it) {
    const double mid = std::sqrt(a * b);
    const double fm = f(mid);
    if ((fm > 0.0) == (fa > 0.0)) {
      a = mid;
      fa = fm;
    } else {
      b = mid;
    }
    if (b / a - 1.0 < 1e-13) break;
  }
  return std::sqrt(a * b);
}

/// The maximum of f near the grid point k of its largest value: a golden-section search in log ω
/// between the neighbours (the grid alone can step over a sharp peak).
template <class F>
double refined_max(F f, const std::vector<double>& w, std::size_t k, double at_grid) {
  double a = std::log(w[k == 0 ? 0 : k - 1]), b = std::log(w[std::min(k + 1, w.size() - 1)]);
  constexpr double kRatio = 0.6180339887498949;
  double best = at_grid;
  double c = b - kRatio * (b - a), d = a + kRatio * (b - a);
  double fc = f(std::exp(c)), fd = f(std::exp(d));
  for (int it = 0; it < 80 && b - a > 1e-14; ++it) {
    if (fc > fd) {
      b = d, d = c, fd = fc;
      c = b - kRatio * (b - a);
      fc = f(std::exp(c));
    } else {
      a = c, c = d, fc = fd;
      d = a + kRatio * (b - a);
      fd = f(std::exp(d));
    }
    best = std::max({best, fc, fd});
  }
  return best;
}

}  // namespace

void LoopMarginsOptions::validate() const {
  if (frequencies < 10 || frequencies > 1'000'000) fail_constraint("", "frequencies", frequencies, "must lie in [10, 1000000]");
  if (max_corners < 2) fail_constraint("", "max_corners", max_corners, "must be at least 2");
  require_non_negative("", "threads", threads);
}

namespace {

/// The frequency-independent factor Λ K (k_s + I) of the loop transfer, once per point.
Eigen::MatrixXcd loop_gain(const Scenario& s, const Eigen::VectorXd& lambda) {
  const Eigen::MatrixXd K = allocation_matrix(s);
  const Eigen::VectorXd D = s.gains.k_s.array() + 1.0;
  return (lambda.asDiagonal() * K * D.asDiagonal()).cast<Complex>();
}

/// loop_transfer with its factor `gain` (loop_gain) formed already.
Eigen::MatrixXcd loop_transfer_with(const Scenario& s, const Eigen::MatrixXcd& gain, double omega) {
  const Eigen::Index n = s.n();
  const Complex jw(0.0, omega);
  const Eigen::MatrixXcd G = (jw * Eigen::MatrixXcd::Identity(n, n) - s.A.cast<Complex>()).partialPivLu().solve(
      s.B.cast<Complex>());  // (sI − A)⁻¹ B
  const Complex integral = 1.0 + s.gains.gamma / jw;
  return gain * integral * G;
}

}  // namespace

Eigen::MatrixXcd loop_transfer(const Scenario& s, const Eigen::VectorXd& lambda, double omega) {
  return loop_transfer_with(s, loop_gain(s, lambda), omega);
}

Eigen::MatrixXd closed_loop_matrix(const Scenario& s, const Eigen::VectorXd& lambda, const Eigen::VectorXd& gain) {
  const Eigen::Index n = s.n();
  const Eigen::MatrixXd K = allocation_matrix(s);
  const Eigen::VectorXd D = s.gains.k_s.array() + 1.0;
  const Eigen::MatrixXd F = s.B * gain.asDiagonal() * lambda.asDiagonal() * K * D.asDiagonal();  // B G Λ K D
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  M.topLeftCorner(n, n) = s.A - F;
  M.topRightCorner(n, n) = -s.gains.gamma * F;
  M.bottomLeftCorner(n, n) = Eigen::MatrixXd::Identity(n, n);
  return M;
}

MarginPoint margins_at(const Scenario& s, const Eigen::VectorXd& lambda, const LoopMarginsOptions& o) {
  const Eigen::Index m = s.m();
  MarginPoint p;
  p.lambda = lambda;
  const Eigen::MatrixXd M = closed_loop_matrix(s, lambda, Eigen::VectorXd::Ones(m));
  const Eigen::MatrixXcd gain = loop_gain(s, lambda);
  const Eigen::VectorXcd eig = M.eigenvalues();
  p.spectral_abscissa = eig.real().maxCoeff();
  p.stable = p.spectral_abscissa < 0.0;
  p.channels.assign(static_cast<std::size_t>(m), ChannelMargins{});
  if (!p.stable) {
    for (ChannelMargins& c : p.channels)
      c = {0.0, 0.0, -kInf, std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};
    return p;
  }
  // The grid spans the loop's time scales: 10^-5 to 10^3 times the largest of 1, γ and the
  // moduli of the eigenvalues of A and of the closed loop.
  double scale = std::max({1.0, s.gains.gamma, eig.cwiseAbs().maxCoeff()});
  if (s.A.size()) scale = std::max(scale, s.A.eigenvalues().cwiseAbs().maxCoeff());
  const double w_lo = 1e-5 * scale, w_hi = 1e3 * scale;
  const int N = o.frequencies;
  std::vector<double> w(static_cast<std::size_t>(N));
  std::vector<Response> r;
  r.reserve(w.size());
  for (int k = 0; k < N; ++k) {
    w[static_cast<std::size_t>(k)] = w_lo * std::pow(w_hi / w_lo, static_cast<double>(k) / (N - 1));
    r.push_back(response(s, gain, w[static_cast<std::size_t>(k)]));
  }
  auto mimo_at = [&](const Eigen::MatrixXcd& S) {
    return Eigen::JacobiSVD<Eigen::MatrixXcd>(S - 0.5 * Eigen::MatrixXcd::Identity(m, m)).singularValues()(0);
  };
  // The grid maximum of σ_max(S − I/2) and its first index.  σ_max(X) ≤ √(‖X‖₁‖X‖_∞), and
  // σ_max(X)⁴ = λ_max(G)² = λ_max(G²) ≤ ‖G²‖_∞ with G = XᴴX (any induced norm bounds the
  // spectral radius), which is much the sharper of the two near the peak; so a grid point whose
  // bound (with headroom for the SVD's rounding and the bound's own) is below the largest value
  // found so far can neither exceed nor tie it: the points are taken in decreasing bound and
  // the scan stops there, with the maximum and the index of the full scan.
  std::vector<double> bound(r.size());
  Eigen::MatrixXcd X(m, m), G(m, m), G2(m, m);
  for (std::size_t k = 0; k < r.size(); ++k) {
    X = r[k].S - 0.5 * Eigen::MatrixXcd::Identity(m, m);
    const Eigen::MatrixXd a = X.cwiseAbs();
    const double one_inf = std::sqrt(a.colwise().sum().maxCoeff() * a.rowwise().sum().maxCoeff());
    G.noalias() = X.adjoint() * X;
    G2.noalias() = G * G;
    const double quartic = std::sqrt(std::sqrt(G2.cwiseAbs().rowwise().sum().maxCoeff()));
    bound[k] = std::min(one_inf, quartic) * (1.0 + kNormBoundHeadroom) + 1e-300;
  }
  std::vector<std::size_t> order(r.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return bound[a] > bound[b]; });
  double worst_mimo = 0.0;
  std::size_t worst_k = 0;
  for (const std::size_t k : order) {
    if (bound[k] < worst_mimo) break;
    const double v = mimo_at(r[k].S);
    if (v > worst_mimo || (v == worst_mimo && v > 0.0 && k < worst_k)) worst_mimo = v, worst_k = k;
  }
  worst_mimo = refined_max([&](double om) { return mimo_at(response(s, gain, om).S); }, w, worst_k, worst_mimo);
  p.disk_margin = worst_mimo > 0.0 ? 1.0 / worst_mimo : kInf;

  for (Eigen::Index j = 0; j < m; ++j) {
    ChannelMargins& c = p.channels[static_cast<std::size_t>(j)];
    c.gain_margin_upper = kInf;
    c.gain_margin_lower = 0.0;
    c.phase_margin = kInf;
    c.phase_crossover = std::numeric_limits<double>::quiet_NaN();
    c.delay_margin = kInf;
    double worst_disk = 0.0;
    std::size_t worst_k = 0;
    auto l_at = [&](double omega) { return response(s, gain, omega).l(j); };
    for (std::size_t k = 0; k < w.size(); ++k) {
      if (const double v = std::abs(r[k].S(j, j) - 0.5); v > worst_disk) worst_disk = v, worst_k = k;
      if (k == 0) continue;
      const Complex a = r[k - 1].l(j), b = r[k].l(j);
      // The negative real axis: Im l changes sign where Re l < 0.
      if ((a.imag() > 0.0) != (b.imag() > 0.0) && (a.real() < 0.0 || b.real() < 0.0)) {
        const double wc = bisect_log([&](double om) { return l_at(om).imag(); }, w[k - 1], w[k]);
        const Complex lc = l_at(wc);
        if (lc.real() < 0.0) {
          const double g = -1.0 / lc.real();  // 1 + g l = 0
          if (g > 1.0) c.gain_margin_upper = std::min(c.gain_margin_upper, g);
          else c.gain_margin_lower = std::max(c.gain_margin_lower, g);
        }
      }
      // Gain crossovers |l| = 1.
      if ((std::abs(a) > 1.0) != (std::abs(b) > 1.0)) {
        const double wc = bisect_log([&](double om) { return std::log(std::abs(l_at(om))); }, w[k - 1], w[k]);
        const Complex lc = l_at(wc);
        // The rotation that takes l(jω_c) to −1: a phase change of either sign moves it there
        // by min(φ, 360° − φ); a delay only lags, by φ.
        const double phi = 180.0 + std::atan2(lc.imag(), lc.real()) * 180.0 / kPi;  // (0, 360]
        const double pm = std::min(phi, 360.0 - phi);
        if (pm < c.phase_margin) {
          c.phase_margin = pm;
          c.phase_crossover = wc;
        }
        c.delay_margin = std::min(c.delay_margin, phi * kPi / 180.0 / wc);
      }
    }
    worst_disk = refined_max([&](double om) { return std::abs(response(s, gain, om).S(j, j) - 0.5); }, w, worst_k,
                             worst_disk);
    c.disk_margin = worst_disk > 0.0 ? 1.0 / worst_disk : kInf;
  }
  return p;
}

LoopMarginsResult loop_margins(const Scenario& s, const LoopMarginsOptions& o) {
  o.validate();
  const int m = s.m();
  LoopMarginsResult res;
  std::vector<std::pair<std::string, Eigen::VectorXd>> points{{"theta_hat", Eigen::VectorXd::Ones(m)}};
  const Eigen::VectorXd lo = Eigen::VectorXd::Ones(m) - s.uncertainty.theta1.minus;
  const Eigen::VectorXd hi = Eigen::VectorXd::Ones(m) + s.uncertainty.theta1.plus;
  res.corners_all = m < 31 && (1L << m) <= o.max_corners;
  if (res.corners_all) {
    for (long v = 0; v < (1L << m); ++v) {
      Eigen::VectorXd x(m);
      for (int j = 0; j < m; ++j) x(j) = (v >> j) & 1L ? hi(j) : lo(j);
      points.emplace_back(fmt::format("corner {}", v), x);
    }
  } else {
    points.emplace_back("all arrays low", lo);
    points.emplace_back("all arrays high", hi);
  }
  res.gain_margin_upper = kInf;
  res.gain_margin_lower = 0.0;
  res.phase_margin = kInf;
  res.delay_margin = kInf;
  res.disk_margin = kInf;
  // Each point on its own (in parallel), then the worst over them in their order.
  std::vector<MarginPoint> computed(points.size());
  parallel_for(
      static_cast<std::int64_t>(points.size()),
      [&](std::int64_t k, int) {
        const auto& [name, lambda] = points[static_cast<std::size_t>(k)];
        computed[static_cast<std::size_t>(k)] = margins_at(s, lambda, o);
        computed[static_cast<std::size_t>(k)].name = name;
      },
      {.threads = o.threads, .progress = {}});
  for (MarginPoint& p : computed) {
    if (!p.stable) {
      ++res.unstable_points;
    } else {
      for (const ChannelMargins& c : p.channels) {
        res.gain_margin_upper = std::min(res.gain_margin_upper, c.gain_margin_upper);
        res.gain_margin_lower = std::max(res.gain_margin_lower, c.gain_margin_lower);
        res.phase_margin = std::min(res.phase_margin, c.phase_margin);
        res.delay_margin = std::min(res.delay_margin, c.delay_margin);
      }
      res.disk_margin = std::min(res.disk_margin, p.disk_margin);
    }
    res.points.push_back(std::move(p));
  }
  res.guarantee = fmt::format(
      "numerical: the linear part of the loop (the sign term of mu1 removed, the guard (6) inactive), broken at the "
      "plant input; frequency response on {} log-spaced frequencies per point with every crossover refined by "
      "bisection; at theta_hat and {} of the theta1 box; not interval-verified",
      o.frequencies, res.corners_all ? "every corner" : "the two uniform corners");
  res.message = res.unstable_points > 0
                    ? fmt::format("the linear part is UNSTABLE at {} of {} points: no margin there", res.unstable_points,
                                  res.points.size())
                    : fmt::format("worst over {} points and {} channels: gain margins {:.4g} and {:.4g}, phase margin "
                                  "{:.4g} deg, delay margin {:.4g} s, multivariable disk margin {:.4g}",
                                  res.points.size(), m, res.gain_margin_lower, res.gain_margin_upper, res.phase_margin,
                                  res.delay_margin, res.disk_margin);
  return res;
}

}  // namespace sjacert
