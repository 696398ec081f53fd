#pragma once
/// Certification of one parameter point θ*: the paper's sufficient conditions, computed
/// exactly where they are algebraic and with stated guarantees where they are suprema in time.
///
///   Ω = B·diag(θ1*/θ̂1), K (allocation (15)), X = Ω·K                       (18)
///   X = S·T (unpivoted LDU)                                                  Lemma 1, (20)
///   Assumption 3: the leading-minors test (used) and PD of the symmetric part (reported)
///   diagonal dominance of T: ε, Q                                            (21)
///   ζ_Nd1, ζ_Ṅd1 along the reference trajectory with the gust                (24)
///   β_ii > (ζ_Nd1 + ζ_Ṅd1/γ)/ε for every diagonal entry of β                 (33)
///   λ0 > ρ2²/(4λ_min(k_s)) with ρ2 = ‖M‖₂, and W ≻ 0                        (46)
///
/// The conditions are evaluated in the scenario's state order (`controller.state_order`,
/// model/state_order.hpp): X, S, T, the margins, ζ per component, β and the k_s tests of the
/// result are stated in that order (CertificationResult::state_order).
///
/// certified = decomposition exists ∧ ε > 0 ∧ β bound ∧ (46).  W ≻ 0 is reported as the less
/// conservative alternative (certified_with_W).  A failing condition is a result, never an
/// exception; only bad input (sizes, non-positive θ*, rank-deficient B̂) throws InputError.

#include <array>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "analysis/certificate/disturbance_sampling.hpp"
#include "analysis/certificate/dominance.hpp"
#include "analysis/certificate/gain_conditions.hpp"
#include "analysis/certificate/prepared_scenario.hpp"
#include "analysis/certificate/zeta.hpp"
#include "model/scenario.hpp"
#include "solvers/st_decomposition.hpp"

namespace sjacert {

struct CertificationOptions {
  StDecompositionOptions decomposition;
  DisturbanceSamplingOptions sampling;  ///< include_gust is ignored: both are computed
  KsConditionOptions ks;

  /// Each part's own validation (InputError naming the field; std::invalid_argument for the
  /// decomposition's, which no file sets).
  void validate() const;
};

/// Assumption 3 in its two readings.
struct Assumption3Result {
  bool minors_positive = false;            ///< every leading principal minor of X > 0 (used)
  double symmetric_part_min_eig = 0.0;     ///< λ_min(½(X + Xᵀ))
  bool symmetric_part_positive_definite = false;  ///< xᵀXx > 0 ∀x ≠ 0 (implies the minors test)
  std::string used = "leading principal minors";  ///< what the certificate uses, and why below
  std::string message;
};

struct BetaConditionResult {
  ZetaBounds zeta;          ///< with the gust (the scenario's disturbance)
  ZetaBounds zeta_no_gust;  ///< the same with the gust switched off
  /// (ζ⁺_Nd1 + ζ⁺_Ṅd1/γ)/ε, eq. (33), with the proven upper bounds ζ⁺ (analysis/certificate/zeta.hpp): what
  /// the verdict uses.
  double required = 0.0;
  double required_sampled = 0.0;  ///< the same from the sampled maxima (reported beside it)
  /// from the proven lower bounds ζ⁻: β_ii ≤ this proves that (33) fails for that entry
  double required_lower = 0.0;
  double required_no_gust = 0.0;
  Eigen::VectorXd given;          ///< diagonal of β
  Eigen::VectorXd margins;        ///< β_ii / required
  bool passed = false;            ///< every β_ii > required (proven)
  bool refuted = false;           ///< some β_ii ≤ required_lower (the failure is proven)
  std::string message;
};

enum class CertificationStatus {
  Certified,     ///< decomposition ∧ dominance ∧ β (33) ∧ k_s (46)
  NotCertified,  ///< some condition fails (CertificationResult::failing), or the controller's
                 ///< sign is not the one the proof assumes
};
inline constexpr std::array<std::pair<CertificationStatus, std::string_view>, 2> kCertificationStatusNames{
    {{CertificationStatus::Certified, "certified"}, {CertificationStatus::NotCertified, "not_certified"}}};
constexpr const auto& enum_names(CertificationStatus) { return kCertificationStatusNames; }

/// The sufficient conditions of the certificate.
enum class CertificationCondition {
  /// The controller integrates μ̇1 = +β sgn(e) (controller.mu1_sign = "convergent"); Theorem 1
  /// is proven for that sign only, so with the sign printed in (16) no condition certifies
  /// (docs/paper-notes.md §5.1).
  ControllerSign,
  Decomposition,  ///< the S·T factorization exists (Lemma 1, (20))
  Dominance,      ///< ε > 0, (21)
  Beta,           ///< β_ii > (ζ_Nd1 + ζ_Ṅd1/γ)/ε for every i, (33)
  Ks,             ///< λ0 > ρ2²/(4 λ_min(k_s)), (46)
};
inline constexpr std::array<std::pair<CertificationCondition, std::string_view>, 5> kCertificationConditionNames{
    {{CertificationCondition::ControllerSign, "controller_sign"},
     {CertificationCondition::Decomposition, "decomposition"},
     {CertificationCondition::Dominance, "dominance"},
     {CertificationCondition::Beta, "beta"},
     {CertificationCondition::Ks, "ks"}}};
constexpr const auto& enum_names(CertificationCondition) { return kCertificationConditionNames; }

/// Why a scenario with controller.mu1_sign = "paper" is never certified.
inline constexpr std::string_view kPaperSignMessage =
    "controller.mu1_sign = \"paper\": Theorem 1 is proven for mu1' = +beta sgn(e) only; with the sign printed "
    "in (16) nothing is certified (docs/paper-notes.md section 5.1)";

struct CertificationResult {
  CertificationStatus status = CertificationStatus::NotCertified;
  bool certified_with_W = false;   ///< the conditions with W ≻ 0 in place of (46)
  std::string message;
  std::vector<CertificationCondition> failing;  ///< the failing conditions, in the order above

  SjaParameters theta;       ///< θ*
  Eigen::VectorXd lambda;    ///< θ1*/θ̂1
  /// The state order of every state-indexed quantity below: analysis state i is configured
  /// state state_order[i] (Omega = P Ω, K = K Pᵀ, X = P X Pᵀ; the identity without
  /// controller.state_order).
  std::vector<int> state_order;
  Eigen::MatrixXd Omega, K, X;

  StDecomposition decomposition;
  Assumption3Result assumption3;
  DominanceResult dominance;       ///< valid when decomposition.exists()
  BetaConditionResult beta;        ///< valid when decomposition.exists()
  KsConditionResult ks;            ///< valid when decomposition.exists()
  bool conditions_evaluated = false;  ///< false when no S·T exists (the rest is not defined)

  // The disturbance sampling used (same for every point of the scenario).
  double horizon = 0.0;
  Eigen::Index samples = 0;
  std::string sampling_message;
  std::string sampling_message_no_gust;
  double chord_tolerance = 0.0;
  double tail_tolerance = 0.0;

  bool certified() const { return status == CertificationStatus::Certified; }
};

/// The scenario-constant part of the certification (K and the N_d samples with the gust on and
/// off), built once; analyze() can then be called for many θ* (thread-safe: const).
class Certifier {
 public:
  /// Analyses in_state_order(scenario).  Throws InputError for a rank-deficient B̂ (through
  /// allocation_matrix).
  explicit Certifier(const Scenario& scenario, const CertificationOptions& options = {});
  /// A view of a prepared scenario, sharing its samples with the other views of it.  It must have
  /// been prepared with options.sampling (the gust on) and without_gust (certifier_sampling);
  /// anything else is a std::invalid_argument.
  Certifier(std::shared_ptr<const PreparedScenario> prepared, const CertificationOptions& options = {});

  /// `sjacert analyze`: every condition at θ*.
  CertificationResult analyze(const SjaParameters& theta_star) const;

  /// The scenario as analysed: in its state order (in_state_order).
  const Scenario& scenario() const { return scenario_; }
  const Eigen::MatrixXd& K() const { return K_; }
  const DisturbanceSamples& samples() const { return samples_; }
  const DisturbanceSamples& samples_no_gust() const { return samples_no_gust_; }
  const ZetaBlocks& zeta_blocks() const { return zeta_blocks_; }  ///< of samples()
  const CertificationOptions& options() const { return options_; }

 private:
  std::shared_ptr<const PreparedScenario> prepared_;
  const std::vector<int>& order_;  ///< the configured state order (analysis_order)
  const Scenario& scenario_;
  CertificationOptions options_;
  const Eigen::MatrixXd& K_;
  const DisturbanceSamples &samples_, &samples_no_gust_;
  const ZetaBlocks &zeta_blocks_, &zeta_blocks_no_gust_;
};

/// The sampling a Certifier's prepared scenario needs: options.sampling with the gust on.
DisturbanceSamplingOptions certifier_sampling(const CertificationOptions& options);

/// One-shot form: Certifier(scenario, options).analyze(theta_star).
/// `sjacert analyze`'s library entry point (`sjacert certify`'s, over the box, is certify() of
/// analysis/box/certify_box.hpp).
CertificationResult analyze(const Scenario& scenario, const SjaParameters& theta_star,
                            const CertificationOptions& options = {});

}  // namespace sjacert
