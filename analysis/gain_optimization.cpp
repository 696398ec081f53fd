#include "analysis/gain_optimization.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <fmt/format.h>

#include "analysis/certification.hpp"
#include "analysis/design.hpp"
#include "analysis/envelope.hpp"
#include "analysis/gain_conditions.hpp"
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
    auto positive = [&](const GainBounds& b, const std::string& name) {
      lo_(k) = to_search(b.min);
      hi_(k) = to_search(b.max);
      bounds_.push_back(b);
      names_.push_back(o.scale == GainScale::Log ? "log(" + name + ")" : name);
      ++k;
    };
    for (int i = 0; i < n_; ++i) positive(o.k_s, fmt::format("k_s[{}]", i + 1));
    for (int i = 0; i < n_; ++i) positive(o.beta, fmt::format("beta[{}]", i + 1));
    positive(o.gamma, "gamma");
    if (o.vary_epsilon_sat) positive(o.epsilon_sat, "epsilon_sat");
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
    for (int i = 0; i < n_; ++i) x(k++) = to_search(t.gains.k_s(i));
    for (int i = 0; i < n_; ++i) x(k++) = to_search(t.gains.beta(i));
    x(k++) = to_search(t.gains.gamma);
    if (o_.vary_epsilon_sat) x(k++) = to_search(t.epsilon_sat);
    for (Eigen::Index c = 0; c < t.Z.cols(); ++c)
      for (Eigen::Index r = 0; r < t.Z.rows(); ++r) x(k++) = t.Z(r, c);
    return x.cwiseMax(lo_).cwiseMin(hi_);
  }

  /// The tuning at search point x.  A coordinate equal to `exact_x` maps back to `exact`'s
  /// value bit for bit (exp(log g) need not be g), so the start point is the start tuning.
  /// Names of the coordinates where the tuning lies outside the box (encode clamps them).
  std::vector<std::string> outside(const Tuning& t) const {
    const Eigen::VectorXd x = encode(t);
    Eigen::VectorXd raw(size());
    int k = 0;
    for (int i = 0; i < n_; ++i) raw(k++) = to_search(t.gains.k_s(i));
    for (int i = 0; i < n_; ++i) raw(k++) = to_search(t.gains.beta(i));
    raw(k++) = to_search(t.gains.gamma);
    if (o_.vary_epsilon_sat) raw(k++) = to_search(t.epsilon_sat);
    std::vector<std::string> out;
    for (int j = 0; j < k; ++j)
      if (!(raw(j) == x(j))) out.push_back(names_[static_cast<std::size_t>(j)]);
    return out;
  }

  Tuning decode(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::VectorXd& exact_x, const Tuning& exact) const {
    Tuning t = exact;
    int k = 0;
    // Only where `exact` lies inside the box (its encoding was not clamped).
    // On a bound, the bound itself (exp(log b) need not be b).
    auto value = [&](double given) {
      const GainBounds& b = bounds_[static_cast<std::size_t>(k)];
      const double v = x(k) == exact_x(k) && to_search(given) == x(k) ? given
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

  const OptimizeSettings& o_;
  int n_;
  Eigen::MatrixXd K0_, N_;
  double z_scale_ = 0.0;
  Eigen::VectorXd lo_, hi_;
  std::vector<GainBounds> bounds_;  ///< of the positive coordinates, in their own units
  std::vector<std::string> names_;
};

bool same_tuning(const Tuning& a, const Tuning& b) {
  return a.gains.k_s == b.gains.k_s && a.gains.beta == b.gains.beta && a.gains.gamma == b.gains.gamma &&
         a.epsilon_sat == b.epsilon_sat && a.K == b.K;
}

// ------------------------------------------------------------------------------------------
// Constraints.

class Constraints {
 public:
  Constraints(const Scenario& s, const GainOptimizationOptions& o, const DeviationBox& train_box)
      : o_(o.problem), criterion_(o.criterion), simulation_(o.simulation) {
    if (o_.v_max) kinds_.push_back(ConstraintKind::PeakVoltage);
    if (o_.require_convergence) kinds_.push_back(ConstraintKind::Convergence);
    if (o_.ks_condition != KsConstraint::Off) kinds_.push_back(ConstraintKind::KsCondition);
    if (o_.beta_condition != BetaConstraint::Off) kinds_.push_back(ConstraintKind::BetaCondition);
    if (o_.min_p_star) kinds_.push_back(ConstraintKind::PStar);
    points_ = certificate_points(s, o_.certificate_points, train_box);
  }

  const std::vector<ConstraintKind>& kinds() const { return kinds_; }
  const std::vector<SjaParameters>& points() const { return points_; }
  bool needs_certificate() const {
    return o_.ks_condition != KsConstraint::Off || o_.beta_condition != BetaConstraint::Off;
  }

  std::string description(ConstraintKind k) const {
    const std::string where = o_.certificate_points == CertificatePoints::Nominal
                                  ? "at the nominal point"
                                  : fmt::format("at the {} corners of the training box", points_.size());
    switch (k) {
      case ConstraintKind::PeakVoltage: return fmt::format("peak v <= {} in every training case", *o_.v_max);
      case ConstraintKind::Convergence:
        return fmt::format("every training case converges (max ||e|| on the last {:g} % below {:g})",
                           100.0 * criterion_.tail_fraction, criterion_.tolerance);
      case ConstraintKind::KsCondition:
        return (o_.ks_condition == KsConstraint::Paper ? "k_s condition (46) " : "k_s condition W > 0 ") + where;
      case ConstraintKind::BetaCondition:
        return std::string("beta bound (33) ") +
               (o_.beta_condition == BetaConstraint::WithGust ? "with the gust " : "with the gust off ") + where;
      case ConstraintKind::PStar: return fmt::format("certified range p* >= {}", *o_.min_p_star);
    }
    return "?";
  }

  std::string guarantee(ConstraintKind k, std::int64_t cases, std::uint64_t seed) const {
    switch (k) {
      case ConstraintKind::PeakVoltage:
      case ConstraintKind::Convergence: return fmt::format("sampled ({} training cases, seed {})", cases, seed);
      case ConstraintKind::KsCondition:
        return o_.certificate_points == CertificatePoints::Nominal
                   ? "exact (algebraic) at the nominal point"
                   : fmt::format("sampled ({} corners), exact at each", points_.size());
      case ConstraintKind::BetaCondition:
        return o_.certificate_points == CertificatePoints::Nominal
                   ? "at the nominal point; zeta by proven bounds in time"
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
    Eigen::VectorXd c(static_cast<Eigen::Index>(kinds_.size()));
    std::vector<PointCheck> checks;
    if (needs_certificate())
      for (const PointData& d : data) checks.push_back(check_point(d, tuned));
    for (std::size_t j = 0; j < kinds_.size(); ++j) {
      double v = 0.0;
      switch (kinds_[j]) {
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
                k.simulation.status == SimulationStatus::Completed
                    ? std::max(kConvergenceFloor, std::log10(std::max(m.tail_max_error, 0.0) / criterion_.tolerance))
                    : std::log10(simulation_.divergence_bound / criterion_.tolerance) +
                          (1.0 - std::clamp(m.end_time / T, 0.0, 1.0));
            v = std::max(v, h);
          }
          break;
        }
        case ConstraintKind::KsCondition:
          v = -kInf;
          for (const PointCheck& p : checks) {
            double h = kUndefinedCondition;
            if (p.defined)
              h = o_.ks_condition == KsConstraint::Paper
                      ? relative_excess(p.ks_required, p.lambda0)
                      : -p.W_min_eig / (std::abs(p.W_min_eig) + p.lambda0);
            v = std::max(v, h);
          }
          break;
        case ConstraintKind::BetaCondition: {
          v = -kInf;
          const int g = o_.beta_condition == BetaConstraint::WithGust ? 0 : 1;
          const double beta_min = tuned.gains.beta.minCoeff();
          for (const PointCheck& p : checks)
            v = std::max(v, p.defined && std::isfinite(p.beta_required[g])
                                ? relative_excess(p.beta_required[g], beta_min)
                                : kUndefinedCondition);
          break;
        }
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
  std::vector<ConstraintKind> kinds_;
  std::vector<SjaParameters> points_;
};

/// Which conditions hold, at the nominal point (and at the constraint's corners when used).
CertificateSummary summarize_certificate(const Scenario& tuned, const std::vector<SjaParameters>& points,
                                         CertificatePoints which, std::optional<double> p_star) {
  CertificateSummary c;
  const std::vector<PointData> data = point_data(tuned, points);
  c.points = static_cast<int>(points.size());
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
                                  points.size());
  if (p_star) {
    c.p_star = p_star;
    c.p_star_guarantee = "verified (interval branch and bound, minors and dominance over the box)";
  }
  return c;
}

}  // namespace

// ------------------------------------------------------------------------------------------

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
  const Constraints constraints(s, options, res.train_box);
  const auto nc = static_cast<int>(constraints.kinds().size());
  res.variable_names = vars.names();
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

  // Certificate data and p* depend on K only: computed once unless the allocation is searched.
  const bool vary_K = o.vary_allocation;
  const std::vector<PointData> fixed_data = constraints.needs_certificate() && !vary_K
                                                ? point_data(start_scenario, constraints.points())
                                                : std::vector<PointData>{};
  const double p_star_start = verified_p_star(s, res.start.K);
  const double fixed_p_star = p_star_start;
  auto constraint_values = [&](const Tuning& t, const Scenario& tuned, const MonteCarloResult& study) {
    const std::vector<PointData> data =
        constraints.needs_certificate() && vary_K ? point_data(tuned, constraints.points()) : fixed_data;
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
  progress.best_violation = violation(start.c);

  // --- the search
  std::map<std::vector<double>, Evaluation> seen;  // by search point, for the best's figures
  auto key_of = [](const Eigen::Ref<const Eigen::VectorXd>& x) { return std::vector<double>(x.data(), x.data() + x.size()); };
  res.start_outside_bounds = vars.outside(res.start);
  if (res.start_outside_bounds.empty()) seen.emplace(key_of(x_start), start);  // the start point is the start
  const bool decided_infeasible = o.min_p_star && !vary_K && fixed_p_star < *o.min_p_star;
  Tuning best_tuning = res.start;
  if (decided_infeasible) {
    res.search.status = GlobalMinimizeStatus::Infeasible;
    res.search.message = fmt::format("not searched: p* = {:.6g} (verified) < {} and p* depends on the allocation "
                                     "only (set optimize.vary_allocation)",
                                     fixed_p_star, *o.min_p_star);
    res.search.x = x_start;
    res.search.f = start.cost.cost;
    res.search.c = start.c;
    res.search.max_violation = violation(start.c);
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
    best_tuning = vars.decode(res.search.x, x_start, res.start);
  }
  res.best = best_tuning;
  for (Eigen::Index j = 0; j < vars.size(); ++j)
    if (vars.lower()(j) < vars.upper()(j) &&
        (res.search.x(j) <= vars.lower()(j) || res.search.x(j) >= vars.upper()(j)))
      res.best_at_bounds.push_back(vars.names()[static_cast<std::size_t>(j)]);
  const auto best_it = seen.find(key_of(res.search.x));
  const Evaluation best = best_it != seen.end() ? best_it->second : evaluate(best_tuning);
  res.training_best = best.cost;

  for (std::size_t j = 0; j < constraints.kinds().size(); ++j) {
    const ConstraintKind k = constraints.kinds()[j];
    res.constraints.push_back({k, constraints.description(k), constraints.guarantee(k, o.train_cases, o.train_seed),
                               start.c(static_cast<Eigen::Index>(j)), best.c(static_cast<Eigen::Index>(j))});
  }

  // --- validation: both tunings on the held-out set, the same scales
  const bool unchanged = same_tuning(res.best, res.start);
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
    res.replay_best = simulate(apply_tuning(s, res.best), theta, so);
  }

  // --- certificates
  const std::vector<SjaParameters> points =
      certificate_points(s, constraints.needs_certificate() ? o.certificate_points : CertificatePoints::Nominal,
                         res.train_box);
  const CertificatePoints which =
      constraints.needs_certificate() ? o.certificate_points : CertificatePoints::Nominal;
  const std::optional<double> p_start = p_star_start;
  const std::optional<double> p_best =
      vary_K && !same_tuning(res.best, res.start) ? std::optional<double>(verified_p_star(s, res.best.K)) : p_start;
  res.certificate_start = summarize_certificate(apply_tuning(s, res.start), points, which, p_start);
  res.certificate_best = summarize_certificate(apply_tuning(s, res.best), points, which, p_best);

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
  const double start_violation = violation(start.c);
  const bool infeasible = decided_infeasible || res.search.status == GlobalMinimizeStatus::Infeasible;
  if (infeasible) {
    res.status = GainOptimizationStatus::Infeasible;
    res.message = decided_infeasible ? "infeasible: " + res.search.message
                                     : fmt::format("infeasible: no evaluated tuning meets the constraints (least "
                                                   "violation {:.4g} after {} evaluations)",
                                                   res.search.max_violation, res.evaluations);
  } else if (unchanged) {
    res.status = GainOptimizationStatus::NoImprovement;
    res.message = fmt::format("no improvement: no tuning beat the start on the training set ({} evaluations)",
                              res.evaluations);
  } else if (start_violation > 0.0) {
    res.status = GainOptimizationStatus::Improved;
    res.message = fmt::format("improved: the start violates the constraints (by {:.4g}), the optimized gains meet "
                              "them; validation cost {:.4g} vs {:.4g} for the start, training {:.4g} vs {:.4g}",
                              start_violation, vb, vs, tb, res.training_start.cost);
  } else if (vb > vs) {
    res.status = GainOptimizationStatus::WorseOnValidation;
    res.message = fmt::format("the optimized gains do WORSE than the start on the validation set: cost {:.4g} vs "
                              "{:.4g} (training: {:.4g} vs {:.4g})",
                              vb, vs, tb, res.training_start.cost);
  } else {
    res.status = GainOptimizationStatus::Improved;
    res.message = fmt::format("improved: validation cost {:.4g} vs {:.4g} for the start; training {:.4g} vs {:.4g}",
                              vb, vs, tb, res.training_start.cost);
  }
  return res;
}

}  // namespace sjacert
