#include "analysis/optimization/gain_optimization.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include <fmt/format.h>

#include "analysis/certificate/certification.hpp"
#include "analysis/box/design.hpp"
#include "analysis/box/envelope.hpp"
#include "analysis/certificate/gain_conditions.hpp"
#include "model/allocation.hpp"
#include "model/enum_names.hpp"
#include "model/input_error.hpp"
#include "model/state_order.hpp"
#include "model/validation.hpp"

namespace sjacert {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// c of a certificate condition at a point where it is undefined (no S·T factorization, or
/// ε ≤ 0): the top of the [−1, 1] scale of the other values.
constexpr double kUndefinedCondition = 1.0;
/// The convergence constraint's per-case value is clamped below at log10(10⁻³): a case far
/// inside the criterion cannot mask another outside it (the max decides), and the value stays
/// finite for a tail error of 0.
constexpr double kConvergenceFloor = -3.0;
/// Corners are enumerated only up to this many arrays (2^16 certificate points).
constexpr int kMaxCornerArrays = 16;
/// Bisection tolerance (absolute in p) of the cheap vertex p* inside the search, as in design.
constexpr double kVertexPStarTolerance = 1e-3;

/// (a − b)/max(a, b) for a, b ≥ 0: ≤ 0 iff a ≤ b, within [−1, 1].
double relative_excess(double a, double b) {
  const double d = std::max(a, b);
  if (!(d > 0.0)) return 0.0;
  if (std::isinf(a)) return std::isinf(b) ? 0.0 : 1.0;
  if (std::isinf(b)) return -1.0;
  return (a - b) / d;
}

DeviationBox symmetric_box(const Scenario& s, double d) {
  const RelativeBounds b = RelativeBounds::symmetric(Eigen::VectorXd::Constant(s.m(), d));
  return {b, b};
}

// ------------------------------------------------------------------------------------------
// Certificate conditions.  Everything this file takes from the certification code
// (Certifier, ks_condition, beta_required, p* of envelope/design) is used here and only here.

/// The gain-independent part at one parameter point for one allocation.
struct PointData {
  bool exists = false;  ///< S·T factorization of X = ΩK (Lemma 1)
  Eigen::MatrixXd S_inv, T;
  double epsilon = 0.0;  ///< (21)
  double zeta_Nd1[2] = {0.0, 0.0};      ///< (24), [0] with the gust, [1] without
  double zeta_Nd1_dot[2] = {0.0, 0.0};
};

/// The gain-dependent checks at one point.
struct PointCheck {
  bool defined = false;
  bool dominance = false;
  double lambda0 = 0.0;
  double ks_required = kInf;  ///< ρ2²/(4λ_min(k_s)), (46)
  double W_min_eig = -kInf;
  double beta_required[2] = {kInf, kInf};
};

std::vector<PointData> point_data(const Scenario& tuned, const std::vector<SjaParameters>& points) {
  CertificationOptions co;
  co.ks.compute_scalings = false;  // only the tests at k_s itself
  const Certifier certifier(tuned, co);
  std::vector<PointData> out;
  out.reserve(points.size());
  for (const SjaParameters& theta : points) {
    const CertificationResult r = certifier.certify(theta);
    PointData d;
    d.exists = r.conditions_evaluated;
    if (d.exists) {
      d.S_inv = r.decomposition.S_inv;
      d.T = r.decomposition.T;
      d.epsilon = r.dominance.epsilon;
      d.zeta_Nd1[0] = r.beta.zeta.Nd1.value;
      d.zeta_Nd1_dot[0] = r.beta.zeta.Nd1_dot.value;
      d.zeta_Nd1[1] = r.beta.zeta_no_gust.Nd1.value;
      d.zeta_Nd1_dot[1] = r.beta.zeta_no_gust.Nd1_dot.value;
    }
    out.push_back(std::move(d));
  }
  return out;
}

PointCheck check_point(const PointData& d, const Scenario& tuned) {
  PointCheck c;
  c.lambda0 = std::min(tuned.gains.gamma, 1.0);
  if (!d.exists) return c;
  c.defined = true;
  c.dominance = d.epsilon > 0.0;
  KsConditionOptions ko;
  ko.compute_scalings = false;
  // S⁻¹ and T are in the certificate's state order (Certifier): A and k_s are taken to it.
  const std::vector<int> order = analysis_order(tuned);
  const KsConditionResult ks = ks_condition(permute_symmetric(tuned.A, order), tuned.gains.gamma,
                                            permute_vector(tuned.gains.k_s, order), d.S_inv, d.T, ko);
  c.ks_required = ks.required;
  c.W_min_eig = ks.W_min_eig;
  for (int g = 0; g < 2; ++g)
    c.beta_required[g] = c.dominance ? beta_required(d.zeta_Nd1[g], d.zeta_Nd1_dot[g], tuned.gains.gamma, d.epsilon)
                                     : kInf;
  return c;
}

/// The rigorous p* of minors and dominance for (B, K) (K in the configured order), in the
/// scenario's state order; 0 when it fails at the nominal point.
double verified_p_star(const Scenario& s, const Eigen::MatrixXd& K) {
  const PStarResult r = p_star_dominance(ordered_B(s), permute_columns(K, analysis_order(s)));
  return r.status == PStarStatus::FailsAtNominal ? 0.0 : r.p_star;
}

double estimated_p_star(const Scenario& s, const Eigen::MatrixXd& K) {
  return vertex_p_star(ordered_B(s), permute_columns(K, analysis_order(s)), PStarOptions{}.max_deviation,
                       kVertexPStarTolerance);
}

/// The certificate points: θ̂, or the 2^m corners of the θ1 box (θ2 = θ̂2: it does not enter Ω).
std::vector<SjaParameters> certificate_points(const Scenario& s, CertificatePoints which, const DeviationBox& box) {
  if (which == CertificatePoints::Nominal) return {s.theta_hat};
  const int m = s.m();
  std::vector<SjaParameters> out;
  for (std::uint64_t v = 0; v < (1ull << m); ++v) {
    SjaParameters p = s.theta_hat;
    for (int j = 0; j < m; ++j)
      p.theta1(j) *= (v >> j) & 1u ? 1.0 + box.theta1.plus(j) : 1.0 - box.theta1.minus(j);
    out.push_back(std::move(p));
  }
  return out;
}

// ------------------------------------------------------------------------------------------
// The search coordinates: [k_s (n), β (n), γ, (ε_sat), (Z ((m−n)·n), column-major)].

class Variables {
 public:
  Variables(const Scenario& s, const OptimizeSettings& o) : o_(o), n_(s.n()) {
    K0_ = allocation_matrix(s);
    if (o.vary_allocation) {
      N_ = null_space_basis(s.B_hat);
      z_scale_ = o.allocation_bound * std::max(1e-300, K0_.cwiseAbs().maxCoeff());
    }
    const int d = size();
    lo_.resize(d);
    hi_.resize(d);
    int k = 0;
    auto positive = [&](const std::optional<GainBounds>& given, const char* key, const std::string& name,
                        double start) {
      VariableRange r;
      r.name = name;
      r.start = start;
      if (given) {
        r.min = given->min;
        r.max = given->max;
        r.source = fmt::format("optimize.{}", key);
      } else {
        r.min = start / o.bound_factor;
        r.max = start * o.bound_factor;
        r.source = fmt::format("start/{0:g} .. start*{0:g} (optimize.bound_factor)", o.bound_factor);
      }
      // A fixed entry (zero width, e.g. a start of 0 with relative bounds) is not searched: its
      // coordinate is the constant 0 (log 0 would not be a finite side).
      lo_(k) = r.fixed() ? 0.0 : to_search(r.min);
      hi_(k) = r.fixed() ? 0.0 : to_search(r.max);
      ranges_.push_back(std::move(r));
      names_.push_back(o.scale == GainScale::Log ? "log(" + name + ")" : name);
      ++k;
    };
    for (int i = 0; i < n_; ++i) positive(o.k_s, "k_s_bounds", fmt::format("k_s[{}]", i + 1), s.gains.k_s(i));
    for (int i = 0; i < n_; ++i) positive(o.beta, "beta_bounds", fmt::format("beta[{}]", i + 1), s.gains.beta(i));
    positive(o.gamma, "gamma_bounds", "gamma", s.gains.gamma);
    if (o.vary_epsilon_sat) positive(o.epsilon_sat, "epsilon_sat_bounds", "epsilon_sat", s.controller.epsilon_sat);
    for (Eigen::Index c = 0; c < n_; ++c)
      for (Eigen::Index r = 0; r < N_.cols(); ++r) {
        lo_(k) = -z_scale_;
        hi_(k) = z_scale_;
        names_.push_back(fmt::format("Z[{},{}]", r + 1, c + 1));
        ++k;
      }
  }

  int size() const {
    return 2 * n_ + 1 + (o_.vary_epsilon_sat ? 1 : 0) + static_cast<int>(N_.cols()) * n_;
  }
  const Eigen::VectorXd& lower() const { return lo_; }
  const Eigen::VectorXd& upper() const { return hi_; }
  const std::vector<std::string>& names() const { return names_; }
  const std::vector<VariableRange>& ranges() const { return ranges_; }

  /// The tuning of the scenario as given (Z = 0 when the allocation is searched).
  Tuning start(const Scenario& s) const {
    Tuning t = scenario_tuning(s);
    if (N_.cols() > 0) t.Z = Eigen::MatrixXd::Zero(N_.cols(), n_);
    return t;
  }

  /// Search coordinates of a tuning, clamped to the box.
  Eigen::VectorXd encode(const Tuning& t) const {
    Eigen::VectorXd x(size());
    int k = 0;
    const std::vector<double> v = positive_values(t);
    for (double g : v) {
      x(k) = ranges_[static_cast<std::size_t>(k)].fixed() ? 0.0 : to_search(g);
      ++k;
    }
    for (Eigen::Index c = 0; c < t.Z.cols(); ++c)
      for (Eigen::Index r = 0; r < t.Z.rows(); ++r) x(k++) = t.Z(r, c);
    return x.cwiseMax(lo_).cwiseMin(hi_);
  }

  /// Names of the coordinates where the tuning lies outside the box (encode clamps them).
  std::vector<std::string> outside(const Tuning& t) const {
    std::vector<std::string> out;
    const std::vector<double> v = positive_values(t);
    for (std::size_t j = 0; j < v.size(); ++j)
      if (!(v[j] >= ranges_[j].min && v[j] <= ranges_[j].max)) out.push_back(names_[j]);
    return out;
  }

  /// The tuning at search point x.  A coordinate equal to `exact_x` maps back to `exact`'s
  /// value bit for bit (exp(log g) need not be g), so the start point is the start tuning.
  Tuning decode(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::VectorXd& exact_x, const Tuning& exact) const {
    Tuning t = exact;
    int k = 0;
    // Only where `exact` lies inside the box (its encoding was not clamped).
    // On a bound, the bound itself (exp(log b) need not be b).
    auto value = [&](double given) {
      const VariableRange& b = ranges_[static_cast<std::size_t>(k)];
      const double v = b.fixed()                                       ? b.min
                       : x(k) == exact_x(k) && to_search(given) == x(k) ? given
                       : x(k) == lo_(k)                                ? b.min
                       : x(k) == hi_(k)                                ? b.max
                                                                       : from_search(x(k));
      ++k;
      return v;
    };
    for (int i = 0; i < n_; ++i) t.gains.k_s(i) = value(exact.gains.k_s(i));
    for (int i = 0; i < n_; ++i) t.gains.beta(i) = value(exact.gains.beta(i));
    t.gains.gamma = value(exact.gains.gamma);
    if (o_.vary_epsilon_sat) t.epsilon_sat = value(exact.epsilon_sat);
    if (N_.cols() > 0) {
      for (Eigen::Index c = 0; c < n_; ++c)
        for (Eigen::Index r = 0; r < N_.cols(); ++r) t.Z(r, c) = x(k++);
      t.K = K0_ + N_ * t.Z;
    }
    return t;
  }

 private:
  double to_search(double v) const { return o_.scale == GainScale::Log ? std::log(v) : v; }
  double from_search(double x) const { return o_.scale == GainScale::Log ? std::exp(x) : x; }

  /// k_s, β, γ (and ε_sat) of a tuning, in coordinate order.
  std::vector<double> positive_values(const Tuning& t) const {
    std::vector<double> v(t.gains.k_s.data(), t.gains.k_s.data() + n_);
    v.insert(v.end(), t.gains.beta.data(), t.gains.beta.data() + n_);
    v.push_back(t.gains.gamma);
    if (o_.vary_epsilon_sat) v.push_back(t.epsilon_sat);
    return v;
  }

  const OptimizeSettings& o_;
  int n_;
  Eigen::MatrixXd K0_, N_;
  double z_scale_ = 0.0;
  Eigen::VectorXd lo_, hi_;
  std::vector<VariableRange> ranges_;  ///< of the positive coordinates, in their own units
  std::vector<std::string> names_;
};

bool same_tuning(const Tuning& a, const Tuning& b) {
  return a.gains.k_s == b.gains.k_s && a.gains.beta == b.gains.beta && a.gains.gamma == b.gains.gamma &&
         a.epsilon_sat == b.epsilon_sat && a.K == b.K;
}

// ------------------------------------------------------------------------------------------
// Constraints.

/// A certificate condition is a strict inequality (β_ii > β_required, λ0 > ρ2²/(4λ_min(k_s)),
/// λ_min(W) > 0, ε > 0): its c = 0 counts as violated, so that a feasible tuning satisfies the
/// condition exactly as the certificate summary counts it.
double strict(double c) { return c == 0.0 ? std::numeric_limits<double>::denorm_min() : c; }

struct ConstraintSpec {
  ConstraintKind kind = ConstraintKind::PeakVoltage;
  ConstraintOrigin origin = ConstraintOrigin::Requested;
};

bool is_certificate_kind(ConstraintKind k) {
  return k == ConstraintKind::Dominance || k == ConstraintKind::KsPaper || k == ConstraintKind::KsW ||
         k == ConstraintKind::BetaWithGust || k == ConstraintKind::BetaWithoutGust;
}

class Constraints {
 public:
  /// `specs` in ConstraintKind order, each kind once; `points` where the certificate kinds are
  /// imposed.
  Constraints(const GainOptimizationOptions& o, std::vector<ConstraintSpec> specs, std::vector<SjaParameters> points)
      : o_(o.problem), criterion_(o.criterion), simulation_(o.simulation), specs_(std::move(specs)),
        points_(std::move(points)) {}

  const std::vector<ConstraintSpec>& specs() const { return specs_; }
  int size() const { return static_cast<int>(specs_.size()); }
  const std::vector<SjaParameters>& points() const { return points_; }
  bool needs_certificate() const {
    return std::any_of(specs_.begin(), specs_.end(), [](const ConstraintSpec& c) { return is_certificate_kind(c.kind); });
  }

  std::string description(const ConstraintSpec& spec) const {
    const std::string where = o_.certificate_points == CertificatePoints::Nominal
                                  ? "at the nominal point"
                                  : fmt::format("at the {} corners of the training box", points_.size());
    const std::string kept = spec.origin == ConstraintOrigin::Kept ? " (kept: the start satisfies it)" : "";
    switch (spec.kind) {
      case ConstraintKind::PeakVoltage: return fmt::format("peak v <= {} in every training case", *o_.v_max);
      case ConstraintKind::Convergence:
        return fmt::format("every training case converges (max ||e|| on the last {:g} % below {:g})",
                           100.0 * criterion_.tail_fraction, criterion_.tolerance);
      case ConstraintKind::Dominance: return "dominance epsilon > 0 (21) " + where + kept;
      case ConstraintKind::KsPaper: return "k_s condition (46) " + where + kept;
      case ConstraintKind::KsW: return "k_s condition W > 0 " + where + kept;
      case ConstraintKind::BetaWithGust: return "beta bound (33) with the gust " + where + kept;
      case ConstraintKind::BetaWithoutGust: return "beta bound (33) with the gust off " + where + kept;
      case ConstraintKind::PStar: return fmt::format("certified range p* >= {}", *o_.min_p_star);
    }
    return "?";
  }

  std::string guarantee(ConstraintKind k, std::int64_t cases, std::uint64_t seed) const {
    const bool nominal = o_.certificate_points == CertificatePoints::Nominal;
    switch (k) {
      case ConstraintKind::PeakVoltage:
      case ConstraintKind::Convergence: return fmt::format("sampled ({} training cases, seed {})", cases, seed);
      case ConstraintKind::Dominance:
      case ConstraintKind::KsPaper:
      case ConstraintKind::KsW:
        return nominal ? "exact (algebraic) at the nominal point"
                       : fmt::format("sampled ({} corners), exact at each", points_.size());
      case ConstraintKind::BetaWithGust:
      case ConstraintKind::BetaWithoutGust:
        return nominal ? "at the nominal point; zeta by proven bounds in time"
                       : fmt::format("sampled ({} corners); zeta by proven bounds in time", points_.size());
      case ConstraintKind::PStar:
        return o_.vary_allocation ? "estimate in the search (vertex test); the result's p* is verified"
                                  : "verified (interval branch and bound; p* depends on K only)";
    }
    return "?";
  }

  /// c_j ≤ 0 for one tuning on the training study; `data` is the certificate data of its K and
  /// `p_star` its p* (estimate or verified).
  Eigen::VectorXd values(const Scenario& tuned, const MonteCarloResult& study, const std::vector<PointData>& data,
                         double p_star) const {
    Eigen::VectorXd c(static_cast<Eigen::Index>(specs_.size()));
    std::vector<PointCheck> checks;
    if (needs_certificate())
      for (const PointData& d : data) checks.push_back(check_point(d, tuned));
    // The worst over the certificate points of a per-point value (undefined points count 1).
    auto worst = [&](auto per_point) {
      double v = -kInf;
      for (std::size_t i = 0; i < checks.size(); ++i)
        v = std::max(v, checks[i].defined ? per_point(checks[i], data[i]) : kUndefinedCondition);
      return strict(v);
    };
    const double beta_min = tuned.gains.beta.size() ? tuned.gains.beta.minCoeff() : 0.0;
    auto beta = [&](int g) {
      return worst([&](const PointCheck& p, const PointData&) {
        return std::isfinite(p.beta_required[g]) ? relative_excess(p.beta_required[g], beta_min) : kUndefinedCondition;
      });
    };
    for (std::size_t j = 0; j < specs_.size(); ++j) {
      double v = 0.0;
      switch (specs_[j].kind) {
        case ConstraintKind::PeakVoltage: {
          double peak = 0.0;
          for (const MonteCarloCase& k : study.cases) peak = std::max(peak, k.simulation.summary.peak_v);
          v = relative_excess(peak, *o_.v_max);
          break;
        }
        case ConstraintKind::Convergence: {
          v = -kInf;
          const double T = simulation_.horizon;
          for (const MonteCarloCase& k : study.cases) {
            const SimulationSummary& m = k.simulation.summary;
            const double h =
                completed_stably(k.simulation)
                    ? std::max(kConvergenceFloor, std::log10(std::max(m.tail_max_error, 0.0) / criterion_.tolerance))
                    : std::log10(simulation_.divergence_bound / criterion_.tolerance) +
                          (1.0 - std::clamp(m.end_time / T, 0.0, 1.0));
            v = std::max(v, h);
          }
          break;
        }
        case ConstraintKind::Dominance:
          v = worst([](const PointCheck&, const PointData& d) { return -d.epsilon / (1.0 + std::abs(d.epsilon)); });
          break;
        case ConstraintKind::KsPaper:
          v = worst([](const PointCheck& p, const PointData&) { return relative_excess(p.ks_required, p.lambda0); });
          break;
        case ConstraintKind::KsW:
          v = worst([](const PointCheck& p, const PointData&) {
            return -p.W_min_eig / (std::abs(p.W_min_eig) + p.lambda0);
          });
          break;
        case ConstraintKind::BetaWithGust: v = beta(0); break;
        case ConstraintKind::BetaWithoutGust: v = beta(1); break;
        case ConstraintKind::PStar: v = (*o_.min_p_star - p_star) / *o_.min_p_star; break;
      }
      c(static_cast<Eigen::Index>(j)) = v;
    }
    return c;
  }

 private:
  const OptimizeSettings& o_;
  ConvergenceCriterion criterion_;
  SimulationSettings simulation_;
  std::vector<ConstraintSpec> specs_;
  std::vector<SjaParameters> points_;
};

/// Which conditions hold for one tuning at the points of `data` (certificate_points order).
CertificateSummary summarize_certificate(const Scenario& tuned, const std::vector<PointData>& data,
                                         CertificatePoints which, std::optional<double> p_star) {
  CertificateSummary c;
  c.points = static_cast<int>(data.size());
  c.beta_required_with_gust = c.beta_required_without_gust = 0.0;
  c.ks_margin = kInf;
  c.W_min_eig = kInf;
  const double beta_min = tuned.gains.beta.size() ? tuned.gains.beta.minCoeff() : 0.0;
  for (const PointData& d : data) {
    const PointCheck p = check_point(d, tuned);
    if (!p.defined) {
      c.beta_required_with_gust = c.beta_required_without_gust = kInf;
      c.ks_margin = c.W_min_eig = -kInf;
      continue;
    }
    ++c.decomposition;
    if (p.dominance) ++c.dominance;
    if (p.dominance && beta_min > p.beta_required[0]) ++c.beta_with_gust;
    if (p.dominance && beta_min > p.beta_required[1]) ++c.beta_without_gust;
    if (p.lambda0 > p.ks_required) ++c.ks_paper;
    if (p.W_min_eig > 0.0) ++c.ks_W;
    c.beta_required_with_gust = std::max(c.beta_required_with_gust, p.beta_required[0]);
    c.beta_required_without_gust = std::max(c.beta_required_without_gust, p.beta_required[1]);
    c.ks_margin = std::min(c.ks_margin, p.lambda0 - p.ks_required);
    c.W_min_eig = std::min(c.W_min_eig, p.W_min_eig);
  }
  c.guarantee = which == CertificatePoints::Nominal
                    ? "exact (algebraic) at the nominal point; the beta bound samples N_d in time"
                    : fmt::format("sampled ({} corners of the training box of theta1, not a proof over the box); "
                                  "exact at each corner, the beta bound samples N_d in time",
                                  data.size());
  if (p_star) {
    c.p_star = p_star;
    c.p_star_guarantee = "verified (interval branch and bound, minors and dominance over the box)";
  }
  return c;
}

/// The conditions `start` satisfies at every point and `best` does not (p*: at least
/// min_p_star, when set), in CertificateCondition order.
std::vector<CertificateCondition> lost_conditions(const CertificateSummary& start, const CertificateSummary& best,
                                                  const std::optional<double>& min_p_star) {
  std::vector<CertificateCondition> out;
  const int n = start.points;
  for (const auto& [condition, a, b] :
       {std::tuple{CertificateCondition::Decomposition, start.decomposition, best.decomposition},
        std::tuple{CertificateCondition::Dominance, start.dominance, best.dominance},
        std::tuple{CertificateCondition::BetaWithGust, start.beta_with_gust, best.beta_with_gust},
        std::tuple{CertificateCondition::BetaWithoutGust, start.beta_without_gust, best.beta_without_gust},
        std::tuple{CertificateCondition::KsPaper, start.ks_paper, best.ks_paper},
        std::tuple{CertificateCondition::KsW, start.ks_W, best.ks_W}})
    if (n > 0 && a == n && b < n) out.push_back(condition);
  if (min_p_star && start.p_star && best.p_star && *start.p_star >= *min_p_star && *best.p_star < *min_p_star)
    out.push_back(CertificateCondition::PStar);
  return out;
}

}  // namespace

// ------------------------------------------------------------------------------------------

std::string_view certificate_condition_label(CertificateCondition c) {
  switch (c) {
    case CertificateCondition::Decomposition: return "the S*T decomposition (Lemma 1)";
    case CertificateCondition::Dominance: return "dominance epsilon > 0 (21)";
    case CertificateCondition::BetaWithGust: return "the beta bound (33) with the gust";
    case CertificateCondition::BetaWithoutGust: return "the beta bound (33) with the gust off";
    case CertificateCondition::KsPaper: return "the k_s condition (46)";
    case CertificateCondition::KsW: return "the k_s condition W > 0";
    case CertificateCondition::PStar: return "p* >= optimize.min_p_star";
  }
  return "?";
}

void GainOptimizationOptions::validate(const Scenario& s) const {
  problem.validate("");
  simulation.validate("");
  criterion.validate("", "");
  if (global == GlobalAlgorithm::None && local == LocalAlgorithm::None)
    throw InputError("--algorithm", "none+none: at least one of the global and local stages is needed");
  const double minimum_budget = global == GlobalAlgorithm::None || local == LocalAlgorithm::None ? 2.0 : 3.0;
  if (!(budget >= minimum_budget))
    fail_constraint("", "--budget", std::to_string(budget),
                    fmt::format("must be >= {} with {} (the start and one evaluation per stage)", minimum_budget,
                                minimum_budget > 2.0 ? "a global and a local stage" : "one stage"));
  if (!(global_share > 0.0 && global_share < 1.0))
    fail_constraint("", "global_share", global_share, "must lie in (0, 1)");
  require_non_negative("", "xtol_abs", xtol_abs);
  require_non_negative("", "ftol_rel", ftol_rel);
  require_in("", "initial_step", initial_step, 0.0, 0.5, "must lie in (0, 0.5]");
  require_non_negative("", "overfit_tolerance", overfit_tolerance);
  require_at_least("", "threads", threads, 0.0);
  if (problem.vary_epsilon_sat) {
    const double floor = s.theta_hat.theta2.minCoeff();
    if (!(problem.epsilon_sat.max < floor))
      fail_constraint("", "optimize.epsilon_sat_bounds", problem.epsilon_sat.max,
                      fmt::format("the maximum must stay below min theta2_hat = {} (the guard (6))", format_value(floor)));
  }
  if (problem.vary_allocation && s.m() <= s.n())
    fail_constraint("", "optimize.vary_allocation", "true",
                    fmt::format("needs more arrays than states (m = {}, n = {}): K = pinv(B_hat) is the only right "
                                "inverse",
                                s.m(), s.n()));
  if (problem.certificate_points == CertificatePoints::Corners && s.m() > kMaxCornerArrays &&
      (problem.ks_condition != KsConstraint::Off || problem.beta_condition != BetaConstraint::Off))
    fail_constraint("", "optimize.certificate_points", "corners",
                    fmt::format("2^{} corners are too many (at most {} arrays)", s.m(), kMaxCornerArrays));
}

GainOptimizationOptions gain_optimization_options(const RunSettings& run) {
  GainOptimizationOptions o;
  o.problem = run.optimize;
  o.simulation = run.simulation;
  o.criterion = run.montecarlo.criterion;
  return o;
}

Scenario apply_tuning(const Scenario& s, const Tuning& t) {
  Scenario out = s;
  out.gains = t.gains;
  out.controller.epsilon_sat = t.epsilon_sat;
  if (t.Z.size() > 0) out.controller.allocation = t.K;
  return out;
}

Tuning scenario_tuning(const Scenario& s) {
  Tuning t;
  t.gains = s.gains;
  t.epsilon_sat = s.controller.epsilon_sat;
  t.K = allocation_matrix(s);
  return t;
}

CaseSetCost training_cost(const Scenario& s, const GainOptimizationOptions& o, const Tuning& t,
                          const CostScales& scales) {
  const MonteCarloOptions train =
      case_set_options(s, o, o.problem.train_cases, o.problem.train_seed, o.problem.train_deviation);
  return case_set_cost(run_monte_carlo(apply_tuning(s, t), train), o.problem, scales);
}

MonteCarloOptions case_set_options(const Scenario& s, const GainOptimizationOptions& o, std::int64_t cases,
                                   std::uint64_t seed, const std::optional<double>& deviation) {
  MonteCarloOptions mo;
  mo.settings.cases = cases;
  mo.settings.seed = seed;
  mo.settings.criterion = o.criterion;
  mo.simulation = o.simulation;
  mo.threads = o.threads;
  mo.recording = SeriesRecording::Off;
  if (deviation) mo.box = symmetric_box(s, *deviation);
  return mo;
}

GainOptimizationResult optimize_gains(const Scenario& s, const GainOptimizationOptions& options) {
  options.validate(s);
  const OptimizeSettings& o = options.problem;
  GainOptimizationResult res;
  res.options = options;
  res.options.progress = nullptr;

  const MonteCarloOptions train = case_set_options(s, options, o.train_cases, o.train_seed, o.train_deviation);
  const std::optional<double> vdev = o.validate_deviation ? o.validate_deviation : o.train_deviation;
  const MonteCarloOptions validate = case_set_options(s, options, o.validate_cases, o.validate_seed, vdev);
  res.train_box = train.box ? *train.box : scenario_deviation_box(s);
  res.validate_box = validate.box ? *validate.box : scenario_deviation_box(s);

  const Variables vars(s, o);
  res.variable_names = vars.names();
  res.ranges = vars.ranges();
  res.start = vars.start(s);
  const Eigen::VectorXd x_start = vars.encode(res.start);

  GainOptimizationProgress progress;
  progress.budget = options.budget;
  auto report = [&](GainOptimizationStage stage) {
    progress.stage = stage;
    if (options.progress) options.progress(progress);
  };

  struct Evaluation {
    CaseSetCost cost;
    Eigen::VectorXd c;
  };
  auto violation = [](const Eigen::VectorXd& c) { return c.size() ? std::max(0.0, c.maxCoeff()) : 0.0; };

  // --- the start: its training study fixes the scales of the cost; it is timed by the caller
  // for the estimate, so the one-time work below comes after its report.
  const Scenario start_scenario = apply_tuning(s, res.start);
  const MonteCarloResult start_study = run_monte_carlo(start_scenario, train);
  res.scales = cost_scales(start_study, o);
  res.training_start = case_set_cost(start_study, o, res.scales);
  res.evaluations = 1;
  progress.evaluations = 1;
  progress.best_cost = res.training_start.cost;
  report(GainOptimizationStage::Start);

  // --- the certificate of the start, at the points where the conditions are imposed; with
  // keep_certificate the conditions it satisfies there become constraints.  Certificate data
  // and p* depend on K only: computed once unless the allocation is searched.
  const bool vary_K = o.vary_allocation;
  const bool requested_certificate = o.ks_condition != KsConstraint::Off || o.beta_condition != BetaConstraint::Off;
  const CertificatePoints which =
      requested_certificate || o.keep_certificate ? o.certificate_points : CertificatePoints::Nominal;
  const std::vector<SjaParameters> points = certificate_points(s, which, res.train_box);
  const std::vector<PointData> start_data = point_data(start_scenario, points);
  const double p_star_start = verified_p_star(s, res.start.K);
  res.certificate_start = summarize_certificate(start_scenario, start_data, which, p_star_start);

  std::vector<ConstraintSpec> specs;
  auto add = [&](ConstraintKind k, ConstraintOrigin origin) {
    for (const ConstraintSpec& c : specs)
      if (c.kind == k) return;
    specs.push_back({k, origin});
  };
  if (o.v_max) add(ConstraintKind::PeakVoltage, ConstraintOrigin::Requested);
  if (o.require_convergence) add(ConstraintKind::Convergence, ConstraintOrigin::Requested);
  if (o.ks_condition == KsConstraint::Paper) add(ConstraintKind::KsPaper, ConstraintOrigin::Requested);
  if (o.ks_condition == KsConstraint::W) add(ConstraintKind::KsW, ConstraintOrigin::Requested);
  if (o.beta_condition == BetaConstraint::WithGust) add(ConstraintKind::BetaWithGust, ConstraintOrigin::Requested);
  if (o.beta_condition == BetaConstraint::WithoutGust)
    add(ConstraintKind::BetaWithoutGust, ConstraintOrigin::Requested);
  if (o.min_p_star) add(ConstraintKind::PStar, ConstraintOrigin::Requested);
  if (o.keep_certificate) {
    const CertificateSummary& a = res.certificate_start;
    const int n = a.points;
    // ε > 0 depends on K only: it can be lost only when K is searched.
    if (vary_K && a.dominance == n) add(ConstraintKind::Dominance, ConstraintOrigin::Kept);
    if (a.ks_paper == n) add(ConstraintKind::KsPaper, ConstraintOrigin::Kept);
    if (a.ks_W == n) add(ConstraintKind::KsW, ConstraintOrigin::Kept);
    if (a.beta_with_gust == n) add(ConstraintKind::BetaWithGust, ConstraintOrigin::Kept);
    if (a.beta_without_gust == n) add(ConstraintKind::BetaWithoutGust, ConstraintOrigin::Kept);
  }
  std::sort(specs.begin(), specs.end(), [](const ConstraintSpec& a, const ConstraintSpec& b) { return a.kind < b.kind; });
  const Constraints constraints(options, specs, points);
  const int nc = constraints.size();

  const double fixed_p_star = p_star_start;
  auto constraint_values = [&](const Tuning& t, const Scenario& tuned, const MonteCarloResult& study) {
    const std::vector<PointData> data =
        constraints.needs_certificate() && vary_K ? point_data(tuned, constraints.points()) : start_data;
    const double p = o.min_p_star ? (vary_K ? estimated_p_star(s, t.K) : fixed_p_star) : 0.0;
    return constraints.values(tuned, study, data, p);
  };
  auto evaluate = [&](const Tuning& t) {
    const Scenario tuned = apply_tuning(s, t);
    const MonteCarloResult study = run_monte_carlo(tuned, train);
    Evaluation e{case_set_cost(study, o, res.scales), constraint_values(t, tuned, study)};
    ++res.evaluations;
    return e;
  };
  const Evaluation start{res.training_start, constraint_values(res.start, start_scenario, start_study)};
  const double start_violation = violation(start.c);
  progress.best_violation = start_violation;

  // --- the search
  std::map<std::vector<double>, Evaluation> seen;  // by search point, for the best's figures
  auto key_of = [](const Eigen::Ref<const Eigen::VectorXd>& x) { return std::vector<double>(x.data(), x.data() + x.size()); };
  res.start_outside_bounds = vars.outside(res.start);
  if (res.start_outside_bounds.empty()) seen.emplace(key_of(x_start), start);  // the start point is the start
  const bool decided_infeasible = o.min_p_star && !vary_K && fixed_p_star < *o.min_p_star;
  if (decided_infeasible) {
    res.search.status = GlobalMinimizeStatus::Infeasible;
    res.search.message = fmt::format("not searched: p* = {:.6g} (verified) < {} and p* depends on the allocation "
                                     "only (set optimize.vary_allocation)",
                                     fixed_p_star, *o.min_p_star);
    res.search.x = x_start;
    res.search.f = start.cost.cost;
    res.search.c = start.c;
    res.search.max_violation = start_violation;
  } else {
    // The wrapper remembers the points it evaluated (reuse_evaluations), so every call is a
    // new point, except the start, which was evaluated above.
    ConstrainedObjective g = [&](const Eigen::Ref<const Eigen::VectorXd>& x) -> ConstrainedValue {
      const std::vector<double> key = key_of(x);
      auto it = seen.find(key);
      if (it == seen.end()) it = seen.emplace(key, evaluate(vars.decode(x, x_start, res.start))).first;
      const Evaluation& e = it->second;
      SearchRecord rec;
      rec.evaluation = static_cast<int>(res.history.size()) + 1;
      rec.cost = e.cost.cost;
      rec.violation = violation(e.c);
      const SearchRecord* prev = res.history.empty() ? nullptr : &res.history.back();
      const bool better = !prev || (rec.violation == 0.0 ? (prev->best_violation > 0.0 || rec.cost < prev->best_cost)
                                                          : (prev->best_violation > 0.0 &&
                                                             rec.violation < prev->best_violation));
      rec.best_cost = better ? rec.cost : prev->best_cost;
      rec.best_violation = better ? rec.violation : prev->best_violation;
      res.history.push_back(rec);
      progress.evaluations = std::max(progress.evaluations, rec.evaluation);
      progress.best_cost = rec.best_cost;
      progress.best_violation = rec.best_violation;
      report(GainOptimizationStage::Search);
      return ConstrainedValue{e.cost.cost, e.c};
    };
    GlobalMinimizeOptions go;
    go.global = options.global;
    go.local = options.local;
    const int after_start = options.budget - 1;
    const int global_budget = options.local == LocalAlgorithm::None   ? after_start
                              : options.global == GlobalAlgorithm::None ? 1
                                                                        : std::max(1, static_cast<int>(std::lround(
                                                                                          options.global_share * options.budget)) - 1);
    go.global_max_evaluations = global_budget;
    go.local_max_evaluations = options.local == LocalAlgorithm::None ? 0
                               : options.global == GlobalAlgorithm::None
                                   ? after_start
                                   : std::max(1, after_start - global_budget);
    // CRS2 and ISRES fill a population of 10(d+1) / 20(d+1) points before they iterate; on a
    // small budget keep it to half of the global stage (and at least d + 2).
    const int d = vars.size();
    const int default_population = options.global == GlobalAlgorithm::Isres ? 20 * (d + 1) : 10 * (d + 1);
    if ((options.global == GlobalAlgorithm::Crs2 || options.global == GlobalAlgorithm::Isres) &&
        default_population > global_budget / 2)
      go.global_population = std::max(d + 2, global_budget / 2);
    go.global_start = x_start;
    go.initial_points = {x_start};
    go.local_xtol_rel = 0.0;
    go.local_xtol_abs = options.xtol_abs;
    go.local_ftol_abs = 0.0;
    go.local_ftol_rel = options.ftol_rel;
    go.local_initial_step = options.initial_step;
    go.seed = options.seed;
    go.reuse_evaluations = true;
    res.search = constrained_minimize(g, nc, vars.lower(), vars.upper(), go);
  }

  // --- the best: the start, unless the search found a tuning that is feasible and strictly
  // better (a lower training cost, or feasible where the start is not).  The search's own best
  // may be worse: the start's projection when the start lies outside the bounds, or the least
  // violation when nothing is feasible.
  const auto found_it = seen.find(key_of(res.search.x));
  const bool found_feasible = found_it != seen.end() && violation(found_it->second.c) == 0.0;
  const bool take_found = !decided_infeasible && found_feasible &&
                          (start_violation > 0.0 || found_it->second.cost.cost < start.cost.cost);
  res.best = take_found ? vars.decode(res.search.x, x_start, res.start) : res.start;
  const Evaluation& best = take_found ? found_it->second : start;
  const bool unchanged = !take_found || same_tuning(res.best, res.start);
  if (!unchanged)
    for (Eigen::Index j = 0; j < vars.size(); ++j)
      if (vars.lower()(j) < vars.upper()(j) &&
          (res.search.x(j) <= vars.lower()(j) || res.search.x(j) >= vars.upper()(j)))
        res.best_at_bounds.push_back(vars.names()[static_cast<std::size_t>(j)]);
  res.training_best = best.cost;

  for (std::size_t j = 0; j < constraints.specs().size(); ++j) {
    const ConstraintSpec& k = constraints.specs()[j];
    res.constraints.push_back({k.kind, k.origin, constraints.description(k),
                               constraints.guarantee(k.kind, o.train_cases, o.train_seed),
                               start.c(static_cast<Eigen::Index>(j)), best.c(static_cast<Eigen::Index>(j))});
  }

  // --- validation: both tunings on the held-out set, the same scales
  const MonteCarloResult vstart = run_monte_carlo(apply_tuning(s, res.start), validate);
  res.validation_start = case_set_cost(vstart, o, res.scales);
  progress.validation_done = 1;
  report(GainOptimizationStage::Validation);
  res.validation_best = unchanged ? res.validation_start
                                  : case_set_cost(run_monte_carlo(apply_tuning(s, res.best), validate), o, res.scales);
  progress.validation_done = 2;
  report(GainOptimizationStage::Validation);

  // --- the start's worst validation case, replayed with its time series for both tunings
  res.replay_case = res.validation_start.worst_index;
  if (res.replay_case >= 0) {
    SimulationOptions so;
    so.settings = options.simulation;
    so.tail_fraction = options.criterion.tail_fraction;
    so.recording = SeriesRecording::Record;
    const SjaParameters theta = draw_case(s, res.validate_box, o.validate_seed, static_cast<std::uint64_t>(res.replay_case));
    res.replay_start = simulate(apply_tuning(s, res.start), theta, so);
    res.replay_best = unchanged ? res.replay_start : simulate(apply_tuning(s, res.best), theta, so);
  }

  // --- the certificate of the best tuning, and what it lost
  if (unchanged) {
    res.certificate_best = res.certificate_start;
  } else {
    const Scenario best_scenario = apply_tuning(s, res.best);
    const std::optional<double> p_best = vary_K ? verified_p_star(s, res.best.K) : p_star_start;
    res.certificate_best = summarize_certificate(
        best_scenario, vary_K ? point_data(best_scenario, points) : start_data, which, p_best);
    res.certificate_lost = lost_conditions(res.certificate_start, res.certificate_best, o.min_p_star);
  }

  // --- verdicts
  const double vb = res.validation_best.cost, vs = res.validation_start.cost, tb = res.training_best.cost;
  const bool larger_box = res.validate_box.theta1.max_deviation() > res.train_box.theta1.max_deviation() ||
                          res.validate_box.theta2.max_deviation() > res.train_box.theta2.max_deviation();
  const double ts = res.training_start.cost;
  const double gap_best = tb > 0.0 ? vb / tb - 1.0 : 0.0, gap_start = ts > 0.0 ? vs / ts - 1.0 : 0.0;
  std::string gap_text = fmt::format("validation cost {:.4g} vs training {:.4g} ({:+.1f} %; the start: {:+.1f} %)",
                                     vb, tb, 100.0 * gap_best, 100.0 * gap_start);
  const bool overfit = gap_best - gap_start > options.overfit_tolerance;
  res.generalization = overfit ? GeneralizationVerdict::Overfit : GeneralizationVerdict::Consistent;
  if (gap_best > 0.0)
    gap_text = "the best gains do worse on validation than on training: " + gap_text;
  else
    gap_text = "the best gains do as well or better on validation than on training: " + gap_text;
  if (overfit)
    gap_text += fmt::format(": {:.1f} points more than the start, over-fitting to the training cases{}",
                            100.0 * (gap_best - gap_start),
                            larger_box ? " (the validation box is also larger)" : "");
  else if (gap_best > 0.0)
    gap_text += fmt::format(": within {:g} points of the start's gap, the sets differ, no sign of over-fitting",
                            100.0 * options.overfit_tolerance);
  res.generalization_message = gap_text;
  const bool infeasible = decided_infeasible || (start_violation > 0.0 && !take_found);
  const std::string outside_note =
      res.start_outside_bounds.empty()
          ? std::string()
          : fmt::format(" (the start lies outside the bounds in {} and stays a candidate)",
                        fmt::join(res.start_outside_bounds, ", "));
  if (!res.certificate_lost.empty()) {
    std::vector<std::string> lost;
    for (CertificateCondition c : res.certificate_lost) lost.emplace_back(certificate_condition_label(c));
    res.status = GainOptimizationStatus::CertificateLost;
    res.message = fmt::format("certificate lost: the best gains fail {} {}, which the start gains satisfy "
                              "(optimize.keep_certificate = {}); training cost {:.4g} vs {:.4g}, validation {:.4g} vs "
                              "{:.4g}",
                              fmt::join(lost, ", "),
                              which == CertificatePoints::Nominal
                                  ? std::string("at the nominal point")
                                  : fmt::format("at the {} corners of the training box", points.size()),
                              o.keep_certificate ? "true" : "false", tb, ts, vb, vs);
  } else if (infeasible) {
    res.status = GainOptimizationStatus::Infeasible;
    res.message = decided_infeasible
                      ? "infeasible: " + res.search.message
                      : fmt::format("infeasible: no evaluated tuning meets the constraints (least violation {:.4g} "
                                    "after {} evaluations); the best is the start",
                                    std::min(res.search.max_violation, start_violation), res.evaluations);
  } else if (unchanged) {
    res.status = GainOptimizationStatus::NoImprovement;
    res.message = fmt::format("no improvement: no feasible tuning beat the start on the training set ({} "
                              "evaluations); the best is the start{}",
                              res.evaluations, outside_note);
  } else if (start_violation > 0.0) {
    res.status = GainOptimizationStatus::Improved;
    res.message = fmt::format("improved: the start violates the constraints (by {:.4g}), the optimized gains meet "
                              "them; validation cost {:.4g} vs {:.4g} for the start, training {:.4g} vs {:.4g}",
                              start_violation, vb, vs, tb, ts);
  } else if (vb > vs) {
    res.status = GainOptimizationStatus::WorseOnValidation;
    res.message = fmt::format("the optimized gains do WORSE than the start on the validation set: cost {:.4g} vs "
                              "{:.4g} (training: {:.4g} vs {:.4g})",
                              vb, vs, tb, ts);
  } else {
    res.status = GainOptimizationStatus::Improved;
    res.message = fmt::format("improved: validation cost {:.4g} vs {:.4g} for the start; training {:.4g} vs {:.4g}",
                              vb, vs, tb, ts);
  }
  return res;
}

}  // namespace sjacert
