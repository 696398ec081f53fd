#include "analysis/certificate/disturbance_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <fmt/format.h>

#include "analysis/certificate/disturbance_model.hpp"
#include "model/input_error.hpp"
#include "model/validation.hpp"
#include "solvers/lyapunov.hpp"

namespace sjacert {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Base grid, before the adaptive refinement: 16 points per reference period and per gust, and a
// step of at most 4 time constants of the fastest mode of A_m, so that no feature falls between
// two base points; the bisection then refines every interval to the chord tolerance.
constexpr double kBaseStepsPerPeriod = 16.0;
constexpr double kBaseStepsPerGust = 16.0;
constexpr double kBaseStepTimesFastestRate = 4.0;
// Horizon bisection: it stops when the bracket is below 1e-9 relative (far finer than any
// tail tolerance needs); 60 halvings reduce any bracket up to max_horizon below that, so the
// cap only guards against a non-finite bracket.
constexpr double kHorizonRelativeTolerance = 1e-9;
constexpr int kMaxHorizonBisections = 60;

/// Relative headroom on the curvature bounds (norms computed in floating point, relative errors
/// ~1e-15): far above the rounding, far below anything that matters.
constexpr double kCurvatureHeadroom = 1e-9;

/// Rigorous bounds of the second time derivatives of N_d and Ṅ_d on an interval [t, t + h] of
/// a segment.  On a segment N_d = N_p + C_N x_tr + ḟ (DisturbanceModel::transient), so
///     N̈_d = N̈_p + C_N y + f⁽³⁾,   y = A_m² x_tr,   ẏ = A_m y,
///     ‖N̈_p‖ ≤ ω² σ_max(N_p)   (N_p is a sinusoid),   ‖f⁽³⁾‖ ≤ ‖g‖ a w³ (in the gust),
///     ‖C_N y(t + s)‖ ≤ min( ‖C_N‖₂ g ‖y(t)‖ ,  ‖C_N y(t)‖ + ‖C_N‖₂ ‖A_m‖₂ h g ‖y(t)‖ ),
/// for 0 ≤ s ≤ h, with g = e^{μ⁺h} ≥ ‖e^{A_m s}‖₂ (μ⁺ the logarithmic norm of A_m, clamped at 0)
/// and y(t + s) − y(t) = ∫ A_m y; the same for Ṅ_d with C_Ṅ and f⁽⁴⁾.
struct CurvatureBound {
  const DisturbanceModel* model = nullptr;
  Eigen::MatrixXd Am2;                         // A_m²
  double mu_plus = 0.0;                        // max(0, λ_max(½(A_m + A_mᵀ)))
  double norm_Am = 0.0, norm_CN = 0.0, norm_CdN = 0.0;
  double periodic_N = 0.0, periodic_dN = 0.0;  // ω² σ_max(N_p), ω² σ_max(Ṅ_p)
  double gust_N = 0.0, gust_dN = 0.0;          // ‖f⁽³⁾‖, ‖f⁽⁴⁾‖ bounds

  /// sup over [t, t + h] ⊂ `seg` of ‖N̈_d‖ and ‖Ṅ̈_d‖.
  std::pair<double, double> over(double t, double h, const DisturbanceSegment& seg) const {
    const Eigen::VectorXd y = Am2 * model->transient(t, seg);
    const double g = std::exp(mu_plus * h), ny = y.norm();
    auto transient = [&](const Eigen::MatrixXd& C, double norm_C) {
      return std::min(norm_C * g * ny, (C * y).norm() + norm_C * norm_Am * h * g * ny);
    };
    const double bN = periodic_N + transient(model->C_N(), norm_CN) + (seg.in_gust ? gust_N : 0.0);
    const double bdN = periodic_dN + transient(model->C_dN(), norm_CdN) + (seg.in_gust ? gust_dN : 0.0);
    return {bN * (1.0 + kCurvatureHeadroom), bdN * (1.0 + kCurvatureHeadroom)};
  }
};

struct Sampler {
  const DisturbanceModel& model;
  const CurvatureBound& curvature;
  Eigen::Index n;
  double tol_N = 0.0, tol_dN = 0.0;
  int max_depth = 30;
  std::size_t max_samples = 0;
  std::vector<double> times;
  std::vector<double> values;  // 2n per sample
  std::vector<unsigned char> final_level;
  double chord_N = 0.0, chord_dN = 0.0;
  double interpolation_N = 0.0, interpolation_dN = 0.0;  // E: max over intervals of h²/8·sup‖v̈‖
  bool limited = false;

  void push(double t, const Eigen::VectorXd& v, unsigned char fin) {
    times.push_back(t);
    values.insert(values.end(), v.data(), v.data() + v.size());
    final_level.push_back(fin);
  }
  void refine(double ta, const Eigen::VectorXd& va, double tb, const Eigen::VectorXd& vb, const DisturbanceSegment& seg,
              int depth) {
    const double tm = 0.5 * (ta + tb);
    const Eigen::VectorXd vm = model.evaluate(tm, seg);
    const Eigen::VectorXd chord = 0.5 * (va + vb);
    const double eN = (vm.head(n) - chord.head(n)).norm();
    const double edN = (vm.tail(n) - chord.tail(n)).norm();
    // The rigorous interpolation bound of the two halves: |v(t) − chord(t)| ≤ h²/8·sup‖v̈‖ on
    // an interval of length h (Peano kernel of linear interpolation).
    const auto [cN, cdN] = curvature.over(ta, tb - ta, seg);
    const double h = 0.5 * (tb - ta);
    const double iN = h * h / 8.0 * cN, idN = h * h / 8.0 * cdN;
    const bool fine = eN <= tol_N && edN <= tol_dN && iN <= tol_N && idN <= tol_dN;
    if (!fine && depth < max_depth && times.size() < max_samples) {
      refine(ta, va, tm, vm, seg, depth + 1);
      refine(tm, vm, tb, vb, seg, depth + 1);
      return;
    }
    if (!fine) limited = true;
    chord_N = std::max(chord_N, eN);
    chord_dN = std::max(chord_dN, edN);
    interpolation_N = std::max(interpolation_N, iN);
    interpolation_dN = std::max(interpolation_dN, idN);
    push(tm, vm, 1);
    push(tb, vb, 0);
  }
};

}  // namespace

void DisturbanceSamplingOptions::validate() const {
  require_positive("", "relative_tolerance", relative_tolerance);
  require_positive("", "tail_tolerance", tail_tolerance);
  require_positive("", "max_horizon", max_horizon);
  if (max_refinement_depth < 0)
    fail_constraint("", "max_refinement_depth", std::to_string(max_refinement_depth), "must be >= 0");
  if (max_samples < 1) fail_constraint("", "max_samples", std::to_string(max_samples), "must be >= 1");
}

DisturbanceSamples sample_disturbances(const Scenario& scenario, const DisturbanceSamplingOptions& options) {
  options.validate();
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

  // The model sees the gust only when it is included.
  Scenario source = scenario;
  source.gust.enabled = out.gust_included;
  const DisturbanceModel model(source);
  out.omega = model.omega();
  out.Nd_periodic = model.Np();
  out.Nd_dot_periodic = model.Ndp();
  out.events_end = model.events_end();
  const double amp_N = sinusoid_amplitude(out.Nd_periodic), amp_dN = sinusoid_amplitude(out.Nd_dot_periodic);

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
    std::vector<DisturbanceSegment> segs;
    if (cuts.size() == 1) cuts.push_back(cuts[0]);
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
      DisturbanceSegment s{cuts[i], cuts[i + 1], false, false};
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
  if (out.omega > 0.0) h0 = std::min(h0, 2.0 * std::numbers::pi / out.omega / kBaseStepsPerPeriod);
  if (model.gust()) h0 = std::min(h0, model.gust_duration_s() / kBaseStepsPerGust);
  if (fastest > 0.0) h0 = std::min(h0, kBaseStepTimesFastestRate / fastest);

  // The base grid's size, before any sample is taken: a window of many spacings is bad input
  // (it would take minutes and gigabytes), named by the key that sets the spacing and the window.
  auto check_grid_size = [&](double T) {
    const double pieces = T / h0;
    if (pieces <= static_cast<double>(options.max_samples)) return;
    std::string spacing;
    if (out.omega > 0.0 && h0 == 2.0 * std::numbers::pi / out.omega / kBaseStepsPerPeriod)
      spacing = fmt::format("reference.frequency (period {:.3g} s)", 2.0 * std::numbers::pi / out.omega);
    else if (model.gust() && h0 == model.gust_duration_s() / kBaseStepsPerGust)
      spacing = fmt::format("the gust's duration {:.3g} s (gust.length, gust.V0)", model.gust_duration_s());
    else
      spacing = fmt::format("the fastest mode of reference.A_m (|lambda| = {:.3g} /s)", fastest);
    const std::string window =
        model.gust() && model.gust_end() >= T * 0.5
            ? fmt::format("gust.onset = {:g} s puts the gust's end at {:.3g} s", model.onset(), model.gust_end())
        : model.has_step() && model.step_time() >= T * 0.5
            ? fmt::format("the reference step at {:.3g} s", model.step_time())
            : fmt::format("the tail of the transient lasts to {:.3g} s", T);
    throw InputError(
        scenario.source.empty() ? std::string("scenario") : scenario.source,
        fmt::format("the disturbance bound zeta would need about {:.3g} samples on [0, {:.4g}] s, more than {}: the "
                    "spacing {:.3g} s is set by {} and {}; shorten that window or lengthen the spacing",
                    pieces, T, options.max_samples, h0, spacing, window));
  };
  check_grid_size(std::max(out.events_end, 0.0));

  auto base_grid = [&](const DisturbanceSegment& s) {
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
  for (const DisturbanceSegment& s : make_segments(out.events_end))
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
      for (int it = 0; it < kMaxHorizonBisections && hi - lo > kHorizonRelativeTolerance * std::max(1.0, hi); ++it) {
        const double mid = 0.5 * (lo + hi);
        (tail_ok(mid) ? hi : lo) = mid;
      }
      T = hi;
    }
  }
  out.horizon = T;
  check_grid_size(T);
  const double xi_T = xi(T);
  out.tail_bound_Nd = norm_CN * xi_T;
  out.tail_bound_Nd_dot = norm_CdN * xi_T;

  // Adaptive grid on [0, T].
  const std::vector<DisturbanceSegment> segments = make_segments(T);
  for (const DisturbanceSegment& s : segments)
    for (double t : base_grid(s)) {
      const Eigen::VectorXd v = model.evaluate(t, s);
      scale_N = std::max(scale_N, v.head(n).norm());
      scale_dN = std::max(scale_dN, v.tail(n).norm());
    }
  CurvatureBound curvature;
  curvature.model = &model;
  {
    const Eigen::MatrixXd& Am = scenario.reference.A_m;
    curvature.Am2 = Am * Am;
    const Eigen::MatrixXd sym = 0.5 * (Am + Am.transpose());
    curvature.mu_plus =
        std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(sym, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff());
    curvature.norm_Am = Am.jacobiSvd().singularValues()(0);
    curvature.norm_CN = norm_CN;
    curvature.norm_CdN = norm_CdN;
  }
  curvature.periodic_N = out.omega * out.omega * amp_N;
  curvature.periodic_dN = out.omega * out.omega * amp_dN;
  curvature.gust_N = model.gust_derivative_bound(3);
  curvature.gust_dN = model.gust_derivative_bound(4);
  Sampler sampler{model, curvature, n, 0.0, 0.0, 30, 0, {}, {}, {}, 0.0, 0.0, 0.0, 0.0, false};
  sampler.max_samples = static_cast<std::size_t>(options.max_samples);
  sampler.tol_N = options.relative_tolerance * scale_N;
  sampler.tol_dN = options.relative_tolerance * scale_dN;
  sampler.max_depth = options.max_refinement_depth;
  for (const DisturbanceSegment& s : segments) {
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
  out.chord_error_Nd = sampler.chord_N;
  out.chord_error_Nd_dot = sampler.chord_dN;
  out.interpolation_bound_Nd = sampler.interpolation_N;
  out.interpolation_bound_Nd_dot = sampler.interpolation_dN;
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

}  // namespace sjacert
