#pragma once
/// Internal to analysis/optimization (not installed): the certificate conditions of the gain
/// search at its certificate points.  Everything the gain optimization takes from the
/// certification code (Certifier, ks_condition, beta_required, p* of envelope/design) is used
/// here and only here.
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "analysis/box/envelope.hpp"
#include "analysis/optimization/gain_optimization.hpp"

namespace sjacert::gain_search {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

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

/// The gain-independent data at each point for the allocation of `tuned`.
std::vector<PointData> point_data(const Scenario& tuned, const std::vector<SjaParameters>& points);
/// The gain-dependent checks of `tuned` at a point of `d`.
PointCheck check_point(const PointData& d, const Scenario& tuned);
/// The rigorous p* of minors and dominance for (B, K) (K in the configured order), in the
/// scenario's state order; 0 when it fails at the nominal point.
double verified_p_star(const Scenario& s, const Eigen::MatrixXd& K);
/// The cheap vertex estimate of p* used inside the search.
double estimated_p_star(const Scenario& s, const Eigen::MatrixXd& K);
/// The certificate points: θ̂, or the 2^m corners of the θ1 box (θ2 = θ̂2: it does not enter Ω).
std::vector<SjaParameters> certificate_points(const Scenario& s, CertificatePoints which, const DeviationBox& box);
/// Which conditions hold for one tuning at the points of `data` (certificate_points order).
CertificateSummary summarize_certificate(const Scenario& tuned, const std::vector<PointData>& data,
                                         CertificatePoints which, std::optional<double> p_star);
/// The conditions `start` satisfies at every point and `best` does not (p*: at least
/// min_p_star, when set), in CertificateCondition order.
std::vector<CertificateCondition> lost_conditions(const CertificateSummary& start, const CertificateSummary& best,
                                                  const std::optional<double>& min_p_star);

}  // namespace sjacert::gain_search
