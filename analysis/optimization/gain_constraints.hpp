#pragma once
/// Internal to analysis/optimization (not installed): the constraints of the gain search, each
/// a value c ≤ 0 when it holds, within [−1, 1] for the certificate kinds.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <fmt/format.h>

#include "analysis/optimization/gain_optimization.hpp"
#include "analysis/optimization/gain_point_certificate.hpp"

namespace sjacert::gain_search {

/// c of a certificate condition at a point where it is undefined (no S·T factorization, or
/// ε ≤ 0): the top of the [−1, 1] scale of the other values.
inline constexpr double kUndefinedCondition = 1.0;
/// The convergence constraint's per-case value is clamped below at log10(10⁻³): a case far
/// inside the criterion cannot mask another outside it (the max decides), and the value stays
/// finite for a tail error of 0.
inline constexpr double kConvergenceFloor = -3.0;

/// (a − b)/max(a, b) for a, b ≥ 0: ≤ 0 iff a ≤ b, within [−1, 1].
inline double relative_excess(double a, double b) {
  const double d = std::max(a, b);
  if (!(d > 0.0)) return 0.0;
  if (std::isinf(a)) return std::isinf(b) ? 0.0 : 1.0;
  if (std::isinf(b)) return -1.0;
  return (a - b) / d;
}

/// A certificate condition is a strict inequality (β_ii > β_required, λ0 > ρ2²/(4λ_min(k_s)),
/// λ_min(W) > 0, ε > 0): its c = 0 counts as violated, so that a feasible tuning satisfies the
/// condition exactly as the certificate summary counts it.
inline double strict(double c) { return c == 0.0 ? std::numeric_limits<double>::denorm_min() : c; }

struct ConstraintSpec {
  ConstraintKind kind = ConstraintKind::PeakVoltage;
  ConstraintOrigin origin = ConstraintOrigin::Requested;
};

inline bool is_certificate_kind(ConstraintKind k) {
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

}  // namespace sjacert::gain_search
