#pragma once
/// The ingredients of the paper's certificate at one parameter point θ* that do not depend on
/// k_s — X = ΩK, its S·T factorization (Lemma 1, (20)), ε and Q of (21), ζ_Nd1 and ζ_Ṅd1 of
/// (24), β_required of (33) — and the two Lyapunov tests (46) and W ≻ 0 at a given k_s.
///
/// Everything here comes from the shared certification kernels (the point evaluator of
/// analysis/certificate/point_evaluator.hpp, the N_d samples of analysis/certificate/disturbance_sampling.hpp and ζ of analysis/certificate/zeta.hpp, the tests
/// of analysis/certificate/gain_conditions.hpp) — the same code paths as certify(), so the same numbers;
/// this file is the only one of the region analysis (analysis/region/attraction_region.hpp) that calls
/// them, so that changes of their interfaces are adapted in one place.  The guarantees are
/// theirs: exact algebra, ζ by proven bounds in time (samples, interpolation bound, tail).

#include <array>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "analysis/certificate/disturbance_sampling.hpp"
#include "analysis/certificate/prepared_scenario.hpp"
#include "analysis/certificate/zeta.hpp"
#include "model/scenario.hpp"

namespace sjacert {

enum class PointCertificateStatus {
  Decomposed,       ///< X = S·T exists: every field is valid
  NoDecomposition,  ///< some leading minor of X is not positive (Lemma 1 fails)
};
inline constexpr std::array<std::pair<PointCertificateStatus, std::string_view>, 2> kPointCertificateStatusNames{
    {{PointCertificateStatus::Decomposed, "decomposed"}, {PointCertificateStatus::NoDecomposition, "no_decomposition"}}};
constexpr const auto& enum_names(PointCertificateStatus) { return kPointCertificateStatusNames; }

struct PointCertificate {
  PointCertificateStatus status = PointCertificateStatus::NoDecomposition;
  std::string message;
  SjaParameters theta;             ///< θ*
  Eigen::VectorXd lambda;          ///< θ1*/θ̂1
  Eigen::MatrixXd X;               ///< ΩK (18)
  Eigen::MatrixXd S, S_inv, T;     ///< (20); valid when Decomposed
  double epsilon = 0.0;            ///< min dominance margin (21); ≤ 0: not dominant
  double Q = 0.0;                  ///< max dominance margin (21), the Q of (36)
  double zeta_Nd1 = 0.0;           ///< (24)
  double zeta_Nd1_dot = 0.0;
  double beta_required = 0.0;      ///< (ζ_Nd1 + ζ_Ṅd1/γ)/ε of (33); +∞ when ε ≤ 0
};

/// The tests of V̇ = −zᵀWz ≤ 0 at one k_s (docs/paper-notes.md §3).
struct LyapunovTests {
  double rho2 = 0.0;           ///< ‖M‖₂, Ñ2 = M z
  double lambda0 = 0.0;        ///< min(γ, 1)
  double lambda_min_ks = 0.0;  ///< λ_min(k_s)
  double paper_margin = 0.0;   ///< λ0 − ρ2²/(4λ_min(k_s)) of (46): > 0 passes
  double W_min_eig = 0.0;      ///< λ_min(W): > 0 passes
};

/// The scalings c for which c·k_s passes one test at a point: one interval (lower, upper)
/// (the margins are concave in c, analysis/certificate/gain_conditions.hpp), ends bisected to 1e-10.
struct TestWindow {
  bool none = true;      ///< no c > 0 passes
  double lower = 0.0;
  double upper = 0.0;    ///< +∞ when unbounded above
  std::string message;
};
struct TestWindows {
  TestWindow paper;  ///< (46)
  TestWindow W;      ///< W ≻ 0
};

/// Built once per scenario (K and the N_d samples); evaluate() is const and thread-safe.
/// The certificate is stated in the scenario's state order (controller.state_order,
/// model/state_order.hpp): X, S, S⁻¹ and T of a PointCertificate are in that order, while the
/// gains passed in are in the configured order (they are permuted here).
class PointCertifier {
 public:
  /// Analyses in_state_order(scenario).  Throws InputError for a rank-deficient B̂ (through
  /// the allocation).
  explicit PointCertifier(const Scenario& scenario);
  /// A view of a prepared scenario (prepared with the default sampling, gust on), sharing its
  /// samples with the other views of it; another sampling is a std::invalid_argument.
  explicit PointCertifier(std::shared_ptr<const PreparedScenario> prepared);

  PointCertificate evaluate(const SjaParameters& theta_star) const;
  /// (46) and W at k_s (diagonal, configured order) for a Decomposed certificate.
  LyapunovTests lyapunov_tests(const PointCertificate& point, const Eigen::VectorXd& k_s) const;
  /// The exact scaling windows of (46) and W for c·k_s0 (configured order; Decomposed
  /// certificate).
  TestWindows scaling_windows(const PointCertificate& point, const Eigen::VectorXd& k_s0) const;

  const Eigen::MatrixXd& K() const { return K_; }  ///< in the state order
  /// The prepared scenario this is a view of.
  const PreparedScenario& prepared() const { return *prepared_; }
  /// The configured state order (analysis state i is configured state order()[i]).
  const std::vector<int>& order() const { return order_; }
  /// How ζ was sampled (horizon, samples, tolerances), for the reports.
  const std::string& sampling_message() const;
  Eigen::Index time_samples() const;

 private:
  std::shared_ptr<const PreparedScenario> prepared_;
  const std::vector<int>& order_;
  const Scenario& scenario_;  ///< in its state order
  const Eigen::MatrixXd& K_;
  const DisturbanceSamples& samples_;
  const ZetaBlocks& blocks_;  ///< of samples_
};

}  // namespace sjacert
