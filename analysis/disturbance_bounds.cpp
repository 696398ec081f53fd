#include "analysis/disturbance_bounds.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

#include <fmt/format.h>

#include "model/gust.hpp"
#include "model/reference.hpp"
#include "solvers/lyapunov.hpp"
#include "solvers/matrix_exponential.hpp"

namespace sjacert {

namespace {

using cd = std::complex<double>;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Columns of `data` by decreasing norm.
void sort_by_norm(const Eigen::MatrixXd& data, Eigen::MatrixXd& sorted, Eigen::VectorXd& norms,
                  std::vector<Eigen::Index>& order) {
  const Eigen::Index K = data.cols();
  const Eigen::VectorXd all = data.colwise().norm().transpose();
  order.resize(static_cast<std::size_t>(K));
  for (Eigen::Index k = 0; k < K; ++k) order[static_cast<std::size_t>(k)] = k;
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return all(a) > all(b); });
  sorted.resize(data.rows(), K);
  norms.resize(K);
  for (Eigen::Index k = 0; k < K; ++k) {
    sorted.col(k) = data.col(order[static_cast<std::size_t>(k)]);
    norms(k) = all(order[static_cast<std::size_t>(k)]);
  }
}

struct Segment {
  double a = 0.0, b = 0.0;
  bool after_step = false;
  bool in_gust = false;
};

/// The exact reference trajectory and N_d, Ṅ_d on it (see the header).
class DisturbanceModel {
 public:
  DisturbanceModel(const Scenario& s, bool include_gust)
      : A_(s.A), A_m_(s.reference.A_m), B_m_(s.reference.B_m), input_(s.reference.input),
        n_(s.n()), prop_(s.reference.A_m) {
    const ReferenceInput& in = input_;
    xp_hat_ = Eigen::VectorXcd::Zero(n_);
    switch (in.kind) {
      case ReferenceInput::Kind::Sine: {
        omega_ = in.frequency;
        const cd jw(0.0, omega_);
        const Eigen::MatrixXcd M = jw * Eigen::MatrixXcd::Identity(n_, n_) - A_m_.cast<cd>();
        xp_hat_ = M.fullPivLu().solve(B_m_.cast<cd>() * (in.amplitude * std::exp(cd(0.0, in.phase))));
        // x_p(t) = Im(x̂ e^{jωt}); N_p = Im(c e^{jωt}), c = jω(A − jωI)x̂; Ṅ_p: jω c.
        const Eigen::VectorXcd c = jw * ((A_.cast<cd>() - jw * Eigen::MatrixXcd::Identity(n_, n_)) * xp_hat_);
        const Eigen::VectorXcd cd_ = jw * c;
        Np_.resize(n_, 2);
        Np_.col(0) = c.real();  // Im(c e^{jωt}) = Re(c) sin ωt + Im(c) cos ωt
        Np_.col(1) = c.imag();
        Ndp_.resize(n_, 2);
        Ndp_.col(0) = cd_.real();
        Ndp_.col(1) = cd_.imag();
        transient0_ = s.xm0 - xp_hat_.imag();
        final_t0_ = 0.0;
        final_x0_ = transient0_;
        break;
      }
      case ReferenceInput::Kind::Step: {
        Np_ = Ndp_ = Eigen::MatrixXd::Zero(n_, 2);
        step_time_ = std::max(0.0, in.step_time);
        x_ss_ = -A_m_.fullPivLu().solve(B_m_ * in.amplitude);
        const Eigen::VectorXd x_at_step = prop_.apply(step_time_, s.xm0);
        transient0_ = s.xm0;
        final_t0_ = step_time_;
        final_x0_ = x_at_step - x_ss_;
        has_step_ = true;
        break;
      }
      case ReferenceInput::Kind::Zero:
        Np_ = Ndp_ = Eigen::MatrixXd::Zero(n_, 2);
        transient0_ = s.xm0;
        final_t0_ = 0.0;
        final_x0_ = s.xm0;
        break;
    }
    if (include_gust && s.gust.enabled) {
      gust_ = true;
      g_ = s.gust.direction;
      onset_ = s.gust.onset;
      end_ = onset_ + gust_duration(s.gust);
      a_ = s.gust.U_ds / (2.0 * s.gust.V0);
      w_ = std::numbers::pi * s.gust.V0 / s.gust.H;
    }
    C_N_ = (A_ - A_m_) * A_m_;
    C_dN_ = C_N_ * A_m_;
  }

  double omega() const { return omega_; }
  const Eigen::MatrixXd& Np() const { return Np_; }
  const Eigen::MatrixXd& Ndp() const { return Ndp_; }
  bool gust() const { return gust_ && end_ > 0.0; }
  double onset() const { return onset_; }
  double gust_end() const { return end_; }
  double gust_duration_s() const { return end_ - onset_; }
  bool has_step() const { return has_step_ && step_time_ > 0.0; }
  double step_time() const { return step_time_; }
  double events_end() const {
    double e = 0.0;
    if (gust()) e = std::max(e, end_);
    if (has_step()) e = std::max(e, step_time_);
    return e;
  }
  const Eigen::MatrixXd& C_N() const { return C_N_; }
  const Eigen::MatrixXd& C_dN() const { return C_dN_; }

  /// Transient part x_m − x_p at a time t ≥ events_end().
  Eigen::VectorXd final_transient(double t) const { return prop_.apply(t - final_t0_, final_x0_); }

  /// [N_d; Ṅ_d] at t, with the formulas of segment `seg` (closed interval: one-sided limits).
  Eigen::VectorXd evaluate(double t, const Segment& seg) const {
    Eigen::VectorXd x;
    double d = 0.0, d1 = 0.0, d2 = 0.0;
    switch (input_.kind) {
      case ReferenceInput::Kind::Sine: {
        const cd e = std::exp(cd(0.0, omega_ * t));
        x = (xp_hat_ * e).imag() + prop_.apply(t, transient0_);
        const ReferenceSignal r = reference_signal(input_, t);
        d = r.value;
        d1 = r.rate;
        d2 = r.acceleration;
        break;
      }
      case ReferenceInput::Kind::Step:
        if (seg.after_step || step_time_ <= 0.0) {
          x = x_ss_ + prop_.apply(t - final_t0_, final_x0_);
          d = input_.amplitude;
        } else {
          x = prop_.apply(t, transient0_);
        }
        break;
      case ReferenceInput::Kind::Zero:
        x = prop_.apply(t, transient0_);
        break;
    }
    const Eigen::VectorXd xd = A_m_ * x + B_m_ * d;
    const Eigen::VectorXd xdd = A_m_ * xd + B_m_ * d1;
    const Eigen::VectorXd xddd = A_m_ * xdd + B_m_ * d2;
    Eigen::VectorXd v(2 * n_);
    v.head(n_) = A_ * xd - xdd;
    v.tail(n_) = A_ * xdd - xddd;
    if (gust_ && seg.in_gust) {
      // The closed form of model/gust.hpp on the closed interval [onset, end].
      const double phase = w_ * (t - onset_);
      v.head(n_) += g_ * (a_ * w_ * std::sin(phase));
      v.tail(n_) += g_ * (a_ * w_ * w_ * std::cos(phase));
    }
    return v;
  }

 private:
  Eigen::MatrixXd A_, A_m_;
  Eigen::VectorXd B_m_;
  ReferenceInput input_;
  Eigen::Index n_;
  MatrixExponential prop_;
  double omega_ = 0.0;
  Eigen::VectorXcd xp_hat_;
  Eigen::MatrixXd Np_, Ndp_;
  Eigen::VectorXd transient0_, final_x0_, x_ss_;
  double final_t0_ = 0.0, step_time_ = 0.0;
  bool has_step_ = false;
  bool gust_ = false;
  Eigen::VectorXd g_;
  double onset_ = 0.0, end_ = 0.0, a_ = 0.0, w_ = 0.0;
  Eigen::MatrixXd C_N_, C_dN_;
};

/// σ_max of an n×2 matrix: the exact sup over t of ‖P·[sin ωt; cos ωt]‖.
double two_column_norm(const Eigen::Ref<const Eigen::MatrixXd>& P) {
  const double a = P.col(0).squaredNorm(), c = P.col(1).squaredNorm(), b = P.col(0).dot(P.col(1));
  const double h = 0.5 * (a - c);
  return std::sqrt(std::max(0.0, 0.5 * (a + c) + std::sqrt(h * h + b * b)));
}

struct Sampler {
  const DisturbanceModel& model;
  Eigen::Index n;
  double tol_N = 0.0, tol_dN = 0.0;
  int max_depth = 30;
  std::vector<double> times;
  std::vector<double> values;  // 2n per sample
  std::vector<unsigned char> final_level;
  double chord_N = 0.0, chord_dN = 0.0;
  bool limited = false;

  void push(double t, const Eigen::VectorXd& v, unsigned char fin) {
    times.push_back(t);
    values.insert(values.end(), v.data(), v.data() + v.size());
    final_level.push_back(fin);
  }
  void refine(double ta, const Eigen::VectorXd& va, double tb, const Eigen::VectorXd& vb, const Segment& seg,
              int depth) {
    const double tm = 0.5 * (ta + tb);
    const Eigen::VectorXd vm = model.evaluate(tm, seg);
    const Eigen::VectorXd chord = 0.5 * (va + vb);
    const double eN = (vm.head(n) - chord.head(n)).norm();
    const double edN = (vm.tail(n) - chord.tail(n)).norm();
    const bool fine = eN <= tol_N && edN <= tol_dN;
    if (!fine && depth < max_depth) {
      refine(ta, va, tm, vm, seg, depth + 1);
      refine(tm, vm, tb, vb, seg, depth + 1);
      return;
    }
    if (!fine) limited = true;
    chord_N = std::max(chord_N, eN);
    chord_dN = std::max(chord_dN, edN);
    push(tm, vm, 1);
    push(tb, vb, 0);
  }
};

}  // namespace

DisturbanceSamples sample_disturbances(const Scenario& scenario, const DisturbanceSamplingOptions& options) {
  DisturbanceSamples out;
  const Eigen::Index n = scenario.n();
  out.gust_included = options.include_gust && scenario.gust.enabled;

  const Eigen::VectorXcd eig = scenario.reference.A_m.eigenvalues();
  double slowest = kInf, fastest = 0.0, max_real = -kInf;
  for (Eigen::Index i = 0; i < eig.size(); ++i) {
    max_real = std::max(max_real, eig(i).real());
    slowest = std::min(slowest, std::abs(eig(i).real()));
    fastest = std::max(fastest, std::abs(eig(i)));
  }
  if (n > 0 && !(max_real < 0.0)) {
    out.status = DisturbanceStatus::ReferenceUnstable;
    out.message = fmt::format(
        "reference model A_m is not Hurwitz (max Re lambda = {:.6g}): x_m is not bounded in general "
        "(Assumption 2), zeta = +inf",
        max_real);
    out.Nd_periodic = out.Nd_dot_periodic = Eigen::MatrixXd::Zero(n, 2);
    out.tail_bound_Nd = out.tail_bound_Nd_dot = kInf;
    return out;
  }

  const DisturbanceModel model(scenario, options.include_gust);
  out.omega = model.omega();
  out.Nd_periodic = model.Np();
  out.Nd_dot_periodic = model.Ndp();
  out.events_end = model.events_end();
  const double amp_N = two_column_norm(out.Nd_periodic), amp_dN = two_column_norm(out.Nd_dot_periodic);

  const Eigen::MatrixXd P = continuous_lyapunov(scenario.reference.A_m, Eigen::MatrixXd::Identity(n, n));
  const double lambda_min_P =
      n > 0 ? Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P, Eigen::EigenvaluesOnly).eigenvalues()(0) : 1.0;
  const double norm_CN = n > 0 ? model.C_N().jacobiSvd().singularValues()(0) : 0.0;
  const double norm_CdN = n > 0 ? model.C_dN().jacobiSvd().singularValues()(0) : 0.0;
  // ξ(T) bounds ‖x_tr(t)‖ for every t ≥ T (the P-norm of the transient never increases).
  auto xi = [&](double T) {
    const Eigen::VectorXd x = model.final_transient(T);
    return std::sqrt(std::max(0.0, x.dot(P * x)) / lambda_min_P);
  };

  // Segment breakpoints: 0, the discontinuities, then the horizon.
  auto make_segments = [&](double T) {
    std::vector<double> cuts{0.0, T};
    if (model.has_step() && model.step_time() < T) cuts.push_back(model.step_time());
    if (model.gust()) {
      if (model.onset() > 0.0 && model.onset() < T) cuts.push_back(model.onset());
      if (model.gust_end() > 0.0 && model.gust_end() < T) cuts.push_back(model.gust_end());
    }
    std::sort(cuts.begin(), cuts.end());
    cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
    std::vector<Segment> segs;
    if (cuts.size() == 1) cuts.push_back(cuts[0]);
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
      Segment s{cuts[i], cuts[i + 1], false, false};
      const double mid = 0.5 * (s.a + s.b);
      s.after_step = mid >= model.step_time();
      s.in_gust = model.gust() && mid >= model.onset() && mid <= model.gust_end();
      if (s.b == s.a) {  // a single point (T = 0)
        s.after_step = model.step_time() <= 0.0;
        s.in_gust = model.gust() && model.onset() <= 0.0 && model.gust_end() >= 0.0;
      }
      segs.push_back(s);
    }
    return segs;
  };

  // Base step: resolves the reference period, the gust and the fastest mode of A_m.
  double h0 = kInf;
  if (out.omega > 0.0) h0 = std::min(h0, 2.0 * std::numbers::pi / out.omega / 16.0);
  if (model.gust()) h0 = std::min(h0, model.gust_duration_s() / 16.0);
  if (fastest > 0.0) h0 = std::min(h0, 4.0 / fastest);

  auto base_grid = [&](const Segment& s) {
    const double len = s.b - s.a;
    const int pieces = len <= 0.0 ? 0 : std::max(2, static_cast<int>(std::ceil(len / std::min(h0, len))));
    std::vector<double> ts;
    ts.push_back(s.a);
    for (int k = 1; k < pieces; ++k) ts.push_back(s.a + len * k / pieces);
    if (pieces > 0) ts.push_back(s.b);
    return ts;
  };

  // Scales for the relative tolerances: the periodic amplitude and N_d on [0, events_end].
  double scale_N = amp_N, scale_dN = amp_dN;
  for (const Segment& s : make_segments(out.events_end))
    for (double t : base_grid(s)) {
      const Eigen::VectorXd v = model.evaluate(t, s);
      scale_N = std::max(scale_N, v.head(n).norm());
      scale_dN = std::max(scale_dN, v.tail(n).norm());
    }

  // Horizon: the smallest T ≥ events_end at which the rigorous tail bound is within tolerance.
  auto tail_ok = [&](double T) {
    const double x = xi(T);
    return norm_CN * x <= options.tail_tolerance * scale_N && norm_CdN * x <= options.tail_tolerance * scale_dN;
  };
  double T = out.events_end;
  if (!tail_ok(T)) {
    const double step = slowest > 0.0 ? 1.0 / slowest : 1.0;
    double lo = T, hi = T + step;
    while (!tail_ok(hi) && hi < options.max_horizon) {
      lo = hi;
      hi = out.events_end + 2.0 * (hi - out.events_end);
    }
    if (hi >= options.max_horizon && !tail_ok(options.max_horizon)) {
      T = std::max(out.events_end, options.max_horizon);
      out.horizon_capped = true;
    } else {
      hi = std::min(hi, options.max_horizon);
      for (int it = 0; it < 60 && hi - lo > 1e-9 * std::max(1.0, hi); ++it) {
        const double mid = 0.5 * (lo + hi);
        (tail_ok(mid) ? hi : lo) = mid;
      }
      T = hi;
    }
  }
  out.horizon = T;
  const double xi_T = xi(T);
  out.tail_bound_Nd = norm_CN * xi_T;
  out.tail_bound_Nd_dot = norm_CdN * xi_T;

  // Adaptive grid on [0, T].
  const std::vector<Segment> segments = make_segments(T);
  for (const Segment& s : segments)
    for (double t : base_grid(s)) {
      const Eigen::VectorXd v = model.evaluate(t, s);
      scale_N = std::max(scale_N, v.head(n).norm());
      scale_dN = std::max(scale_dN, v.tail(n).norm());
    }
  Sampler sampler{model, n, 0.0, 0.0, 30, {}, {}, {}, 0.0, 0.0, false};
  sampler.tol_N = options.relative_tolerance * scale_N;
  sampler.tol_dN = options.relative_tolerance * scale_dN;
  sampler.max_depth = options.max_refinement_depth;
  for (const Segment& s : segments) {
    const std::vector<double> ts = base_grid(s);
    Eigen::VectorXd va = model.evaluate(ts[0], s);
    sampler.push(ts[0], va, 0);
    for (std::size_t k = 1; k < ts.size(); ++k) {
      const Eigen::VectorXd vb = model.evaluate(ts[k], s);
      sampler.refine(ts[k - 1], va, ts[k], vb, s, 0);
      va = vb;
    }
  }

  const Eigen::Index K = static_cast<Eigen::Index>(sampler.times.size());
  out.t = Eigen::Map<const Eigen::VectorXd>(sampler.times.data(), K);
  const Eigen::Map<const Eigen::MatrixXd> V(sampler.values.data(), 2 * n, K);
  out.Nd = V.topRows(n);
  out.Nd_dot = V.bottomRows(n);
  out.final_level = std::move(sampler.final_level);
  sort_by_norm(out.Nd, out.Nd_by_norm, out.Nd_norms, out.Nd_order);
  sort_by_norm(out.Nd_dot, out.Nd_dot_by_norm, out.Nd_dot_norms, out.Nd_dot_order);
  out.chord_error_Nd = sampler.chord_N;
  out.chord_error_Nd_dot = sampler.chord_dN;
  out.refinement_limited = sampler.limited;
  out.min_step = kInf;
  out.max_step = 0.0;
  for (Eigen::Index k = 1; k < K; ++k) {
    const double h = out.t(k) - out.t(k - 1);
    if (h > 0.0) out.min_step = std::min(out.min_step, h);
    out.max_step = std::max(out.max_step, h);
  }
  if (!(out.min_step < kInf)) out.min_step = 0.0;
  out.message = fmt::format(
      "{} samples on [0, {:.4g}] s (spacing {:.3g} to {:.3g} s, chord tolerance {:.1g} relative){}; exact "
      "steady-state amplitude and a Lyapunov bound on the transient for t > {:.4g} s{}",
      K, T, out.min_step, out.max_step, options.relative_tolerance,
      out.refinement_limited ? " [refinement depth limit reached]" : "", T,
      out.horizon_capped ? " [horizon capped: tail bound above tolerance]" : "");
  return out;
}

namespace {

/// Upper bound on ‖S⁻¹‖₂ for a symmetric S⁻¹: min(Frobenius, max column sum).
double spectral_bound(const Eigen::Ref<const Eigen::MatrixXd>& S_inv) {
  return std::min(S_inv.norm(), S_inv.cwiseAbs().colwise().sum().maxCoeff());
}

/// max_k ‖S⁻¹v_k‖² over the samples ordered by decreasing norm, in blocks into `buffer`,
/// stopping when bound·‖v_k‖ < max (then no later sample can reach the max: it is the same
/// number as the max over every sample).  Also the position of the max in that order.  The one
/// code path for the ζ value, so the evaluator and the full report give identical numbers.
/// Fixed-size kernel (the paper's n = 3): the same max, checked column by column.
template <int N>
double max_squared_norm_fixed(const Eigen::Ref<const Eigen::MatrixXd>& S_inv, const Eigen::MatrixXd& sorted,
                              const Eigen::VectorXd& norms, double bound, Eigen::Index* arg) {
  constexpr double kSlack = 1.0 + 1e-12;
  const Eigen::Matrix<double, N, N> Si = S_inv;
  const Eigen::Map<const Eigen::Matrix<double, N, Eigen::Dynamic>> V(sorted.data(), N, sorted.cols());
  double best = 0.0, best_norm = 0.0;
  Eigen::Index best_k = 0;
  for (Eigen::Index k = 0; k < V.cols(); ++k) {
    if (bound * norms(k) * kSlack < best_norm) break;
    const double m = (Si * V.col(k)).squaredNorm();
    if (m > best) {
      best = m;
      best_norm = std::sqrt(m);
      best_k = k;
    }
  }
  if (arg) *arg = best_k;
  return best;
}

double max_squared_norm(const Eigen::Ref<const Eigen::MatrixXd>& S_inv, const Eigen::MatrixXd& sorted,
                        const Eigen::VectorXd& norms, Eigen::MatrixXd& buffer, Eigen::Index* arg = nullptr) {
  const Eigen::Index K = sorted.cols(), B = buffer.cols();
  const double bound = spectral_bound(S_inv);
  if (S_inv.rows() == 3) return max_squared_norm_fixed<3>(S_inv, sorted, norms, bound, arg);
  // A relative slack far above rounding keeps the early exit exact in floating point.
  constexpr double kSlack = 1.0 + 1e-12;
  double best = 0.0, best_norm = 0.0;
  Eigen::Index best_k = 0;
  for (Eigen::Index k0 = 0; k0 < K; k0 += B) {
    if (bound * norms(k0) * kSlack < best_norm) break;
    const Eigen::Index b = std::min(B, K - k0);
    buffer.leftCols(b).noalias() = S_inv.lazyProduct(sorted.middleCols(k0, b));
    Eigen::Index j = 0;
    const double m = buffer.leftCols(b).colwise().squaredNorm().maxCoeff(&j);
    if (m > best) {
      best = m;
      best_norm = std::sqrt(m);
      best_k = k0 + j;
    }
  }
  if (arg) *arg = best_k;
  return best;
}

}  // namespace

namespace {

ZetaBound zeta_one(const DisturbanceSamples& s, const Eigen::MatrixXd& S_inv, const Eigen::MatrixXd& data,
                   const Eigen::MatrixXd& sorted, const Eigen::VectorXd& norms,
                   const std::vector<Eigen::Index>& order, const Eigen::MatrixXd& periodic, double tau,
                   double chord) {
  ZetaBound z;
  const Eigen::Index n = S_inv.rows();
  if (s.status != DisturbanceStatus::Bounded) {
    z.value = z.sampled = z.tail = z.upper_estimate = kInf;
    z.per_component = Eigen::VectorXd::Constant(n, kInf);
    return z;
  }
  const double norm_F = S_inv.norm();
  Eigen::MatrixXd buffer(n, std::min<Eigen::Index>(kZetaBlockColumns, std::max<Eigen::Index>(1, data.cols())));
  Eigen::Index arg = 0;
  z.sampled = data.cols() > 0 ? std::sqrt(max_squared_norm(S_inv, sorted, norms, buffer, &arg)) : 0.0;
  z.attained_at = data.cols() > 0 ? s.t(order[static_cast<std::size_t>(arg)]) : 0.0;
  const Eigen::MatrixXd Pp = S_inv * periodic;
  z.steady_state_amplitude = two_column_norm(Pp);
  z.tail = z.steady_state_amplitude + norm_F * tau;
  z.value = std::max(z.sampled, z.tail);
  z.tail_dominates = z.tail > z.sampled;
  z.sampling_error_estimate = norm_F * chord;
  z.upper_estimate = std::max(z.sampled + z.sampling_error_estimate, z.tail);
  // Per component, and the max before the final refinement level.
  const Eigen::MatrixXd Y = S_inv * data;
  z.per_component = Eigen::VectorXd::Zero(n);
  double coarse = 0.0;
  for (Eigen::Index k = 0; k < Y.cols(); ++k) {
    z.per_component = z.per_component.cwiseMax(Y.col(k).cwiseAbs());
    if (!s.final_level[static_cast<std::size_t>(k)]) coarse = std::max(coarse, Y.col(k).norm());
  }
  z.last_refinement_change = z.sampled - coarse;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double amp_i = std::hypot(Pp(i, 0), Pp(i, 1));
    z.per_component(i) = std::max(z.per_component(i), amp_i + S_inv.row(i).norm() * tau);
  }
  return z;
}

}  // namespace

ZetaBounds zeta_bounds(const DisturbanceSamples& samples, const Eigen::MatrixXd& S_inv) {
  ZetaBounds z;
  z.Nd1 = zeta_one(samples, S_inv, samples.Nd, samples.Nd_by_norm, samples.Nd_norms, samples.Nd_order,
                   samples.Nd_periodic, samples.tail_bound_Nd, samples.chord_error_Nd);
  z.Nd1_dot = zeta_one(samples, S_inv, samples.Nd_dot, samples.Nd_dot_by_norm, samples.Nd_dot_norms,
                       samples.Nd_dot_order, samples.Nd_dot_periodic, samples.tail_bound_Nd_dot,
                       samples.chord_error_Nd_dot);
  return z;
}

ZetaEvaluator::ZetaEvaluator(const DisturbanceSamples& samples, Eigen::Index block)
    : samples_(&samples),
      buffer_(samples.Nd.rows(), std::min<Eigen::Index>(block, std::max<Eigen::Index>(1, samples.Nd.cols()))),
      periodic_(samples.Nd.rows(), 2) {}

ZetaEvaluator::Values ZetaEvaluator::operator()(const Eigen::Ref<const Eigen::MatrixXd>& S_inv) {
  const DisturbanceSamples& s = *samples_;
  Values v;
  if (s.status != DisturbanceStatus::Bounded) {
    v.zeta_Nd1 = v.zeta_Nd1_dot = kInf;
    return v;
  }
  const double norm_F = S_inv.norm();
  const bool any = s.Nd.cols() > 0;
  const double sN = any ? std::sqrt(max_squared_norm(S_inv, s.Nd_by_norm, s.Nd_norms, buffer_)) : 0.0;
  const double sdN = any ? std::sqrt(max_squared_norm(S_inv, s.Nd_dot_by_norm, s.Nd_dot_norms, buffer_)) : 0.0;
  periodic_.noalias() = S_inv * s.Nd_periodic;
  const double tN = two_column_norm(periodic_) + norm_F * s.tail_bound_Nd;
  periodic_.noalias() = S_inv * s.Nd_dot_periodic;
  const double tdN = two_column_norm(periodic_) + norm_F * s.tail_bound_Nd_dot;
  v.zeta_Nd1 = std::max(sN, tN);
  v.zeta_Nd1_dot = std::max(sdN, tdN);
  return v;
}

double beta_required(double zeta_Nd1, double zeta_Nd1_dot, double gamma, double epsilon) {
  if (!(epsilon > 0.0) || !(gamma > 0.0)) return kInf;
  return (zeta_Nd1 + zeta_Nd1_dot / gamma) / epsilon;
}

}  // namespace sjacert
