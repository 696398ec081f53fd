#include "analysis/region/attraction_region.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "analysis/certificate/certification.hpp"
#include "model/enum_names.hpp"
#include "model/state_order.hpp"
#include "model/validation.hpp"
#include "solvers/random_stream.hpp"
#include "solvers/trust_region.hpp"

namespace sjacert {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::string_view kNoSet = "no certified set: ";

const char* status_text(RegionStatus s) {
  switch (s) {
    case RegionStatus::Certified: return "certified";
    case RegionStatus::NoDecomposition: return "no S*T factorization of X (Lemma 1, (20))";
    case RegionStatus::NotDominant: return "T is not diagonally dominant (21)";
    case RegionStatus::ReferenceUnstable: return "the reference model is not stable (Assumption 2)";
    case RegionStatus::BetaFails: return "the beta bound (33) fails";
    case RegionStatus::KsFails: return "the k_s condition fails";
    case RegionStatus::GuardExceeded: return "the guard (6) is reached by the reference, gust and offset alone";
    case RegionStatus::OriginOutside: return "V(0) at e(0) = 0 is not below the certified level";
    case RegionStatus::ControllerSign: return "the mu1 sign printed in (16) (controller.mu1_sign = \"paper\")";
  }
  return "?";
}

}  // namespace

void AttractionRegionOptions::validate() const {
  if (rho_f.empty()) fail_constraint("", "rho_f", "[]", "needs at least one coefficient ([0] for none)");
  for (std::size_t k = 0; k < rho_f.size(); ++k) {
    const std::string key = fmt::format("rho_f[{}]", k);
    require_finite("", key, rho_f[k]);
    require_non_negative("", key, rho_f[k]);
  }
  require_in("", "radius_tolerance", radius_tolerance, 0.0, 0.1, "must lie in (0, 0.1]");
}

double InitialLevel::value(const Eigen::VectorXd& e) const {
  return 0.5 * e.dot(H0 * e) + g0.dot(e) + beta_Q.dot(e.cwiseAbs()) + c0;
}

AttractionRegionAnalyzer::AttractionRegionAnalyzer(const Scenario& scenario, const AttractionRegionOptions& options)
    : AttractionRegionAnalyzer((options.validate(), prepare_scenario(scenario)), options) {}

AttractionRegionAnalyzer::AttractionRegionAnalyzer(std::shared_ptr<const PreparedScenario> prepared,
                                                   const AttractionRegionOptions& options)
    : options_((options.validate(), options)),
      certifier_(std::move(prepared)),
      guard_model_(certifier_.prepared().ordered) {
  order_ = certifier_.prepared().order;
  scenario_ = certifier_.prepared().ordered;
  for (std::size_t k = 0; k < options_.rho_f.size(); ++k) has_rho_f_ = has_rho_f_ || options_.rho_f[k] > 0.0;
  method_ = scenario_.n() <= kMaxSignPatternStates ? RadiusMethod::SignPatterns : RadiusMethod::CauchySchwarz;
}

double AttractionRegionAnalyzer::rho_f(double s) const {
  double v = 0.0;
  for (std::size_t k = options_.rho_f.size(); k-- > 0;) v = v * s + options_.rho_f[k];  // Horner
  return v;
}

double AttractionRegionAnalyzer::rho_f_inverse(double target) const {
  bool grows = false;
  for (std::size_t k = 1; k < options_.rho_f.size(); ++k) grows = grows || options_.rho_f[k] > 0.0;
  if (!grows) return kInf;  // ρ_f ≡ c0 < target
  double lo = 0.0, hi = 1.0;
  while (rho_f(hi) < target && hi < 1e300) {
    lo = hi;
    hi *= 2.0;
  }
  for (int it = 0; it < 400 && hi - lo > options_.radius_tolerance * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (rho_f(mid) < target ? lo : hi) = mid;
  }
  return lo;  // ρ_f(lo) < target: the region ‖z‖ < lo is inside the one of the exact s*
}

PointCertificate AttractionRegionAnalyzer::certificate(const SjaParameters& theta_star) const {
  return certifier_.evaluate(theta_star);
}

RegionPoint AttractionRegionAnalyzer::prepare(const SjaParameters& theta_star, const Eigen::VectorXd& beta) const {
  const Scenario& s = scenario_;
  const Eigen::Index n = s.n();
  RegionPoint p;
  p.certificate = certifier_.evaluate(theta_star);
  p.beta = beta;
  const Eigen::VectorXd beta_ordered = permute_vector(beta, order_);  // the certificate's order
  const PointCertificate& c = p.certificate;
  p.guard = guard_model_.evaluate(theta_star, certifier_.K(), c.X);

  if (c.status != PointCertificateStatus::Decomposed) {
    p.status = RegionStatus::NoDecomposition;
    p.message = std::string(kNoSet) + c.message;
    return p;
  }
  const Eigen::MatrixXd& S_inv = c.S_inv;
  const Eigen::VectorXd S_inv_eig =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S_inv, Eigen::EigenvaluesOnly).eigenvalues();
  p.S_inv_norm = S_inv_eig(n - 1);
  p.eta1 = 0.5 * std::min(1.0, S_inv_eig(0));
  p.eta2 = std::max(0.5 * S_inv_eig(n - 1), 1.0);

  // c_guard (k_s-independent), whenever the guard bound exists.
  bool guard_ok = p.guard.status == GuardBoundStatus::Bounded;
  if (guard_ok) {
    double level = kInf;
    for (Eigen::Index i = 0; i < s.m(); ++i) {
      const Eigen::VectorXd ai = p.guard.a.col(i);
      const double q = ai.head(n).squaredNorm() + ai.tail(n).dot(c.S * ai.tail(n));  // a_iᵀH⁻¹a_i
      const double room = p.guard.ceiling(i) - p.guard.signal(i);
      if (!(room > 0.0)) {
        guard_ok = false;
        level = kNaN;
        p.guard_array = static_cast<int>(i);
        break;
      }
      if (q > 0.0 && room * room / (2.0 * q) < level) {
        level = room * room / (2.0 * q);
        p.guard_array = static_cast<int>(i);
      }
    }
    p.guard_level = level;
  }

  auto fail = [&](RegionStatus st, const std::string& why) {
    p.status = st;
    p.message = std::string(kNoSet) + why;
  };
  // The proof's premise (as certify): with the sign printed in (16) nothing is certified.
  if (s.controller.mu1_sign != Mu1Sign::Convergent) {
    fail(RegionStatus::ControllerSign, std::string(kPaperSignMessage));
    return p;
  }
  if (!(c.epsilon > 0.0)) {
    fail(RegionStatus::NotDominant, fmt::format("T is not diagonally dominant (21): epsilon = {:.6g}", c.epsilon));
    return p;
  }
  if (!guard_model_.reference_stable()) {
    fail(RegionStatus::ReferenceUnstable, p.guard.message);
    return p;
  }
  Eigen::Index worst = 0;
  const double beta_min = beta.minCoeff(&worst);
  if (!(std::isfinite(c.beta_required) && beta_min > c.beta_required)) {
    fail(RegionStatus::BetaFails,
         fmt::format("the beta bound (33) fails: beta_{0}{0} = {1:.6g} <= beta_required = {2:.6g}", worst + 1, beta_min,
                     c.beta_required));
    return p;
  }
  if (p.guard.status != GuardBoundStatus::Bounded) {
    fail(RegionStatus::NoDecomposition, p.guard.message);
    return p;
  }
  if (!guard_ok) {
    const int i = p.guard_array;
    fail(RegionStatus::GuardExceeded,
         fmt::format("the guard (6) of array {} is reached without any tracking error: the signal bound b = {:.6g} "
                     "(offset {:.4g}, reference {:.4g}, transient {:.4g}, gust {:.4g}) is not below the ceiling "
                     "theta2_hat - epsilon_sat = {:.6g}",
                     i + 1, p.guard.signal(i), p.guard.signal_constant(i), p.guard.signal_periodic(i),
                     p.guard.signal_transient(i), p.guard.signal_gust(i), p.guard.ceiling(i)));
    return p;
  }

  // V(0) as a function of e(0).
  InitialLevel& v = p.initial;
  const Eigen::MatrixXd G = s.A + s.gains.gamma * Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd SG = S_inv * G;
  v.H0 = Eigen::MatrixXd::Identity(n, n) + G.transpose() * SG;
  v.H0 = 0.5 * (v.H0 + v.H0.transpose());
  v.g0 = SG.transpose() * p.guard.N0 - S_inv * p.guard.Nd0;
  v.beta_Q = c.Q * beta_ordered;
  v.c0 = 0.5 * p.guard.N0.dot(S_inv * p.guard.N0);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(v.H0);
  v.H0_eigenvalues = es.eigenvalues();
  v.H0_eigenvectors = es.eigenvectors();

  p.status = RegionStatus::Certified;
  p.message = fmt::format("the k_s-independent conditions hold; guard level c_guard = {:.6g} (array {})", p.guard_level,
                          p.guard_array + 1);
  auto [R, point] = radius_for_level(v, p.guard_level, method_);
  p.guard_radius = R;
  if (point.size() > 0) p.guard_radius_point = unpermute_vector(point, order_);
  return p;
}

double AttractionRegionAnalyzer::sphere_max(const InitialLevel& v, double R, RadiusMethod method) const {
  const Eigen::Index n = v.g0.size();
  if (method == RadiusMethod::CauchySchwarz)
    return trust_region_max(v.H0_eigenvalues, v.H0_eigenvectors, v.g0, R).value + v.beta_Q.norm() * R + v.c0;
  double best = -kInf;
  Eigen::VectorXd g(n);
  for (std::uint64_t mask = 0; mask < (std::uint64_t{1} << n); ++mask) {
    for (Eigen::Index i = 0; i < n; ++i) g(i) = v.g0(i) + ((mask >> i) & 1u ? -v.beta_Q(i) : v.beta_Q(i));
    best = std::max(best, trust_region_max(v.H0_eigenvalues, v.H0_eigenvectors, g, R).value);
  }
  return best + v.c0;
}

std::pair<double, Eigen::VectorXd> AttractionRegionAnalyzer::radius_for_level(const InitialLevel& v, double level,
                                                                              RadiusMethod method) const {
  const Eigen::Index n = v.g0.size();
  if (!(v.c0 < level)) return {kNaN, Eigen::VectorXd()};
  if (std::isinf(level)) return {kInf, Eigen::VectorXd()};
  // Any R at which some sign pattern (or the bound) reaches the level stops the ball.  The
  // max over the sphere is at least ½λ_max(H₀)R² + c₀, so R_hi below reaches it.
  auto below = [&](double R) {
    if (method == RadiusMethod::CauchySchwarz) return sphere_max(v, R, method) < level;
    Eigen::VectorXd g(n);
    for (std::uint64_t mask = 0; mask < (std::uint64_t{1} << n); ++mask) {
      for (Eigen::Index i = 0; i < n; ++i) g(i) = v.g0(i) + ((mask >> i) & 1u ? -v.beta_Q(i) : v.beta_Q(i));
      if (!(trust_region_max(v.H0_eigenvalues, v.H0_eigenvectors, g, R).value + v.c0 < level)) return false;
    }
    return true;
  };
  double lo = 0.0, hi = std::sqrt(2.0 * (level - v.c0) / v.H0_eigenvalues(n - 1));
  for (int it = 0; it < 64 && below(hi); ++it) {  // rounding only
    lo = hi;
    hi *= 2.0;
  }
  for (int it = 0; it < 200 && hi - lo > options_.radius_tolerance * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (below(mid) ? lo : hi) = mid;
  }
  // The limiting direction: the sign pattern with the largest max at hi, its maximiser.
  Eigen::VectorXd boundary;
  double best = -kInf;
  Eigen::VectorXd g(n);
  const std::uint64_t patterns = method == RadiusMethod::SignPatterns ? (std::uint64_t{1} << n) : 1;
  for (std::uint64_t mask = 0; mask < patterns; ++mask) {
    for (Eigen::Index i = 0; i < n; ++i)
      g(i) = v.g0(i) + (method == RadiusMethod::SignPatterns ? ((mask >> i) & 1u ? -v.beta_Q(i) : v.beta_Q(i)) : 0.0);
    TrustRegionMax t = trust_region_max(v.H0_eigenvalues, v.H0_eigenvectors, g, lo, TrustRegionOutput::ValueAndPoint);
    if (t.value > best) {
      best = t.value;
      boundary = std::move(t.point);
    }
  }
  return {lo, boundary};
}

CertifiedSet AttractionRegionAnalyzer::certified_set(const RegionPoint& p, const Eigen::VectorXd& k_s,
                                                     LyapunovTest test) const {
  CertifiedSet cs;
  cs.test = test;
  cs.method = method_;
  cs.guard_level = p.guard_level;
  const bool early = p.status == RegionStatus::NoDecomposition || p.status == RegionStatus::NotDominant ||
                     p.status == RegionStatus::ReferenceUnstable || p.status == RegionStatus::BetaFails ||
                     p.status == RegionStatus::ControllerSign;
  if (p.certificate.status != PointCertificateStatus::Decomposed) {
    cs.status = p.status;
    cs.message = p.message;
    return cs;
  }
  const LyapunovTests t = certifier_.lyapunov_tests(p.certificate, k_s);
  cs.rho2 = t.rho2;
  const double kappa = p.S_inv_norm, f0 = rho_f(0.0);
  bool passes = false;
  double s_star = kInf;
  const char* test_name = test == LyapunovTest::Paper ? "(46)" : "W > 0";
  if (test == LyapunovTest::Paper) {
    const double limit = t.lambda_min_ks > 0.0 ? 2.0 * std::sqrt(t.lambda0 * t.lambda_min_ks) : 0.0;
    const double rho2_0 = t.rho2 + kappa * f0;
    cs.test_margin = t.lambda_min_ks > 0.0 ? t.lambda0 - rho2_0 * rho2_0 / (4.0 * t.lambda_min_ks) : -kInf;
    passes = rho2_0 < limit;
    if (passes && has_rho_f_) s_star = rho_f_inverse((limit - t.rho2) / kappa);
  } else {
    cs.test_margin = t.W_min_eig - kappa * f0;
    passes = cs.test_margin > 0.0;
    if (passes && has_rho_f_) {
      s_star = rho_f_inverse(t.W_min_eig / kappa);
      // (46) bounds the same V̇ another way (it absorbs the ρ_f term with k_s, which the crude
      // λ_min(W) bound does not): where it holds, V̇ < 0 on its ball too, so the larger one is
      // valid.
      const double limit = t.lambda_min_ks > 0.0 ? 2.0 * std::sqrt(t.lambda0 * t.lambda_min_ks) : 0.0;
      if (t.rho2 + kappa * f0 < limit) s_star = std::max(s_star, rho_f_inverse((limit - t.rho2) / kappa));
    }
  }
  if (early) {
    cs.status = p.status;
    cs.message = p.message + (passes ? "" : fmt::format(" (and {} fails)", test_name));
    return cs;
  }
  if (!passes) {
    cs.status = RegionStatus::KsFails;
    cs.message = test == LyapunovTest::Paper
                     ? fmt::format("no certified set: (46) fails, lambda0 - rho2^2/(4 lambda_min(k_s)) = {:.6g} with "
                                   "rho2 = {:.6g}{}",
                                   cs.test_margin, t.rho2, f0 > 0.0 ? " + ||S^-1|| rho_f(0)" : "")
                     : fmt::format("no certified set: W is not positive definite, lambda_min(W){} = {:.6g}",
                                   f0 > 0.0 ? " - ||S^-1|| rho_f(0)" : "", cs.test_margin);
    if (p.status == RegionStatus::GuardExceeded) cs.message += "; also: " + p.message.substr(kNoSet.size());
    return cs;
  }
  if (p.status != RegionStatus::Certified) {
    cs.status = p.status;
    cs.message = p.message;
    return cs;
  }
  cs.lyapunov_radius = s_star;
  cs.lyapunov_level = std::isinf(s_star) ? kInf : p.eta1 * s_star * s_star;
  cs.standard_radius = std::isinf(s_star) ? kInf : std::sqrt(p.eta1 / p.eta2) * s_star;
  const bool lyapunov_binds = cs.lyapunov_level < p.guard_level;
  cs.level = lyapunov_binds ? cs.lyapunov_level : p.guard_level;
  cs.binding = lyapunov_binds ? RegionLimit::Lyapunov : RegionLimit::Guard;
  if (!(p.initial.c0 < cs.level)) {
    cs.status = RegionStatus::OriginOutside;
    cs.message = fmt::format(
        "no certified set: at e(0) = 0, V(0) = N(0)^T S^-1 N(0)/2 = {:.6g} is not below the {} level {:.6g}",
        p.initial.c0, to_string(cs.binding), cs.level);
    return cs;
  }
  if (lyapunov_binds) {
    auto [R, point] = radius_for_level(p.initial, cs.level, method_);
    cs.radius = R;
    if (point.size() > 0) cs.boundary_point = unpermute_vector(point, order_);
  } else {
    cs.radius = p.guard_radius;
    cs.boundary_point = p.guard_radius_point;
  }
  cs.status = RegionStatus::Certified;
  cs.message = fmt::format("certified by {}: ||e(0)|| < {:.6g} stays in V < {:.6g} ({} limit{})", test_name, cs.radius,
                           cs.level, to_string(cs.binding),
                           cs.binding == RegionLimit::Guard ? fmt::format(", array {}", p.guard_array + 1) : "");
  return cs;
}

BoxSamples sample_parameter_box(const Scenario& s, int samples, std::uint64_t seed) {
  BoxSamples out;
  out.seed = seed;
  const Eigen::Index m = s.m();
  const RelativeBounds& b1 = s.uncertainty.theta1;
  const RelativeBounds& b2 = s.uncertainty.theta2;
  // The coordinates with a nonzero width: (array, which parameter).
  std::vector<std::pair<Eigen::Index, int>> free;
  for (Eigen::Index j = 0; j < m; ++j)
    if (b1.minus(j) + b1.plus(j) > 0.0) free.emplace_back(j, 1);
  for (Eigen::Index j = 0; j < m; ++j)
    if (b2.minus(j) + b2.plus(j) > 0.0) free.emplace_back(j, 2);
  if (free.size() <= 16) {
    const std::uint64_t count = std::uint64_t{1} << free.size();
    for (std::uint64_t v = 0; v < count; ++v) {
      SjaParameters p = s.theta_hat;
      for (std::size_t k = 0; k < free.size(); ++k) {
        const auto [j, which] = free[k];
        const RelativeBounds& b = which == 1 ? b1 : b2;
        const double ratio = (v >> k) & 1u ? 1.0 + b.plus(j) : 1.0 - b.minus(j);
        (which == 1 ? p.theta1 : p.theta2)(j) *= ratio;
      }
      out.points.push_back(std::move(p));
    }
    out.vertices = static_cast<std::int64_t>(count);
  }
  for (int k = 0; k < samples; ++k) {
    RandomStream stream(seed, kBoxStreamOffset + static_cast<std::uint64_t>(k));
    SjaParameters p = s.theta_hat;
    for (int which = 1; which <= 2; ++which)
      for (Eigen::Index j = 0; j < m; ++j) {
        const RelativeBounds& b = which == 1 ? b1 : b2;
        const double w = 0.5 * (b.minus(j) + b.plus(j)), c = 0.5 * (b.plus(j) - b.minus(j));
        (which == 1 ? p.theta1 : p.theta2)(j) *= 1.0 + w * stream.uniform_symmetric() + c;
      }
    out.points.push_back(std::move(p));
  }
  out.uniform = samples;
  return out;
}

BoxRegionResult box_region(const AttractionRegionAnalyzer& analyzer, const std::vector<RegionPoint>& prepared,
                           const Eigen::VectorXd& k_s, LyapunovTest test) {
  BoxRegionResult r;
  r.test = test;
  r.points = static_cast<std::int64_t>(prepared.size());
  // Rank (certified, radius or headroom): smaller is worse.
  bool worst_certified = true;
  double worst_key = kInf;
  RegionStatus worst_status = RegionStatus::Certified;
  std::string worst_message;
  for (std::size_t k = 0; k < prepared.size(); ++k) {
    const CertifiedSet cs = analyzer.certified_set(prepared[k], k_s, test);
    const bool certified = cs.status == RegionStatus::Certified;
    if (certified) ++r.certified_points;
    const double key = certified ? cs.radius : prepared[k].guard.headroom;
    const bool worse = (worst_certified && !certified) || (worst_certified == certified && key < worst_key) ||
                       r.worst_index < 0;
    if (worse) {
      worst_certified = certified;
      worst_key = key;
      worst_status = cs.status;
      worst_message = cs.message;
      r.worst_index = static_cast<std::int64_t>(k);
    }
  }
  r.status = worst_status;
  if (r.points == 0) {
    r.message = "no box points";
  } else if (r.status == RegionStatus::Certified) {
    r.radius = worst_key;
    r.message = fmt::format("every one of the {} sampled box points is certified; smallest radius {:.6g} at point {}",
                            r.points, r.radius, r.worst_index);
  } else {
    r.message = fmt::format("{} of {} sampled box points have no certified set; worst (point {}, {}): {}",
                            r.points - r.certified_points, r.points, r.worst_index, status_text(r.status),
                            worst_message);
  }
  return r;
}

}  // namespace sjacert
