#pragma once
/// The certified attraction region of the paper's Lyapunov argument, (34)–(49), including the
/// guard (6) that the proof leaves out (issue 8).
///
/// Preconditions (any one failing: no certified set, and the status names it):
///   S·T exists (Lemma 1, (20)); ε > 0 (21); β_ii > β_required = (ζ_Nd1 + ζ_Ṅd1/γ)/ε (33) for
///   every i; and V̇ ≤ −zᵀWz < 0 for z ≠ 0 by the paper's test (46) λ0 > ρ2²/(4λ_min(k_s)) —
///   or, separately, by the exact quadratic-form test W ≻ 0 (docs/paper-notes.md §3).  With
///   beta_margin F, β_ii = F·β_required: these are not the paper's β.
///
/// The Lyapunov function (40):  V = ½eᵀe + ½rᵀS⁻¹r + P = ½zᵀHz + P,  H = diag(I, S⁻¹),
/// w = [z; √P] (34), P(0) = Q Σ_i β_ii |e_i(0)| − e(0)ᵀN_d1(0) (36) — the paper's scalar β in
/// βQ|e(0)| read per diagonal entry, as in (A.11) — and P(t) ≥ 0 by Lemma 2 under (33).
///
/// Global for the unclipped loop.  For the paper's time-only disturbance Ñ2 = M z exactly, so
/// ρ2 = ‖M(k_s)‖ is constant and, when (46) or W ≻ 0 holds, V̇ ≤ 0 for every z: no sublevel
/// set is limited by the Lyapunov argument.  The limit is the guard (6).  Along the unclipped
/// loop u_d,i = a_iᵀz − F_i N(t) and the signal part is at most b_i (analysis/region/guard_bound.hpp),
/// so on the sublevel set {V ≤ c}, whose projection onto z is exactly the ellipsoid
/// {½zᵀHz ≤ c} (P ≥ 0, and P = 0 is allowed), the closed form
///     sup_{½zᵀHz ≤ c} a_iᵀz = √(2c·a_iᵀH⁻¹a_i),   H⁻¹ = diag(I, S),
/// gives u_d,i < h_i = θ̂2_i − ε_sat for all t whenever c < c_guard with
///     c_guard = min_i (h_i − b_i)² / (2 a_iᵀH⁻¹a_i)      (requires h_i > b_i for every i).
/// Argument: if V(0) < c_guard, then until the first time the guard acts the loop is the one of
/// the proof, V(t) ≤ V(0) < c_guard, hence u_d,i(t) ≤ √(2V(t)a_iᵀH⁻¹a_i) + b_i < h_i — so that
/// time never comes; V̇ ≤ −zᵀWz then gives z → 0 by (47)–(51).
///
/// The state-dependent disturbance option.  A bound ‖ḟ(x,t) − ḟ(x_m,t)‖ ≤ ρ_f(‖z‖)‖z‖, ρ_f a
/// nondecreasing polynomial with nonnegative coefficients, adds S⁻¹(ḟ(x,t) − ḟ(x_m,t)) to Ñ2
/// ((12), (23)), so ρ2(s) = ‖M‖ + ‖S⁻¹‖ρ_f(s) (32) and (46) holds only on ‖z‖ < s* with
///     (46):  s* = ρ2⁻¹(2√(λ0 λ_min(k_s)))                          (48),
///     W:     s* = ρ_f⁻¹(λ_min(W)/‖S⁻¹‖)   (V̇ ≤ −(λ_min(W) − ‖S⁻¹‖ρ_f(‖z‖))‖z‖²),
///            or the (46) value where (46) also holds and gives more (both bound the same V̇;
///            the λ_min(W) bound does not let k_s absorb the ρ_f term, (46) does).
/// Since V ≥ ½zᵀHz ≥ η1‖z‖² with η1 = ½min(1, λ_min(S⁻¹)) (43), {V ≤ c} lies in ‖z‖ < s* for
/// c < c_lyap = η1 s*².  The paper's standard form (49) is ‖w(0)‖ < √(η1/η2)·s*, η2 from (43)
/// (reported as standard_radius); sublevel sets of V itself are less conservative and are what
/// is used.  Only the derivative of the state-dependent term enters (44); its value would also
/// enter N(t) and the guard bound, which is taken as the modelled (time-only) disturbance.
///
/// The certified set is {V < c*}, c* = min(c_guard, c_lyap); `binding` says which one is the
/// minimum (c_lyap = +∞ when ρ_f = 0, so then the guard binds and nothing depends on k_s except
/// whether (46) / W holds).
///
/// The certified radius.  With x(0) = x_m(0) + e(0) and the controller states zero
/// (μ0(0) = μ1(0) = 0, hence u_d(0) = 0), the model gives ė(0) = A e(0) + N(0), so
/// r(0) = G e(0) + N(0), G = A + γI, and
///     V(0) = ½e₀ᵀH₀e₀ + g₀ᵀe₀ + Q Σ β_ii|e₀,i| + c₀,
///     H₀ = I + GᵀS⁻¹G,  g₀ = GᵀS⁻¹N(0) − S⁻¹N_d(0),  c₀ = ½N(0)ᵀS⁻¹N(0).
/// V(0) is convex in e₀, so the largest ball ‖e₀‖ ≤ R inside {V(0) < c*} is found from its max
/// over spheres.  Since Σβ_i|e_i| = max over the 2ⁿ sign vectors σ of Σβ_iσ_ie_i, the max over
/// the sphere is EXACTLY the max over σ of a trust-region maximum of a quadratic, which has the
/// dual (S-lemma, strong duality) value
///     max_{‖e‖=R} ½eᵀH₀e + gᵀe = min_{μ>λ_max(H₀)} ½gᵀ(μI − H₀)⁻¹g + ½μR²;
/// every μ gives an upper bound, so a radius accepted by the bisection is certified whatever
/// the accuracy of the minimisation in μ.  R is bisected per σ to radius_tolerance (relative).
/// For n > kMaxSignPatternStates the |·|₁ term is bounded by Q‖β‖₂R instead (Cauchy–Schwarz):
/// a rigorous but smaller radius (method CauchySchwarz).
///
/// Guarantee of the radius: exact for the stated V(0) and c* (up to the bisection tolerance);
/// c_guard uses the rigorous signal bound b; ζ (hence β_required and (33)) is a proven bound in time
/// with a rigorous tail (analysis/certificate/disturbance_sampling.hpp, analysis/certificate/zeta.hpp).  The certificate is the paper's
/// Lemma 2 as stated; its appendix proof is complete for T = I only (docs/paper-notes.md §5.7).
///
/// Worst case over the box: the scenario's uncertainty box (θ1 and θ2 ratios; θ2 enters
/// through d0) is sampled — its 2^(2m) vertices (when 2m ≤ 16) and `box_samples` uniform points,
/// point k from RandomStream(seed, kBoxStreamOffset + k) — and the minimum radius is reported
/// with the label "sampled"; it is not a bound over the box.

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "analysis/region/guard_bound.hpp"
#include "analysis/certificate/point_certificate.hpp"
#include "analysis/certificate/prepared_scenario.hpp"
#include "model/run_settings.hpp"
#include "model/scenario.hpp"

namespace sjacert {

/// The test of V̇ < 0 a certified set rests on.
enum class LyapunovTest {
  Paper,  ///< (46): λ0 > ρ2²/(4λ_min(k_s))
  W,      ///< W ≻ 0 (docs/paper-notes.md §3), less conservative
};
inline constexpr std::array<std::pair<LyapunovTest, std::string_view>, 2> kLyapunovTestNames{
    {{LyapunovTest::Paper, "paper_46"}, {LyapunovTest::W, "w"}}};
constexpr const auto& enum_names(LyapunovTest) { return kLyapunovTestNames; }

/// Certified, or the first condition that fails (in this order).
enum class RegionStatus {
  Certified,
  NoDecomposition,    ///< Lemma 1 / (20): a leading minor of X is not positive
  NotDominant,        ///< (21): ε ≤ 0
  ReferenceUnstable,  ///< Assumption 2: A_m not Hurwitz
  BetaFails,          ///< (33): some β_ii ≤ β_required
  KsFails,            ///< (46) (or W ≻ 0), at z → 0 when ρ_f(0) > 0
  GuardExceeded,      ///< (6): h_i ≤ b_i — the reference, gust and offset alone reach the guard
  OriginOutside,      ///< V(0) at e(0) = 0 is already ≥ c* (r(0) = N(0) is too large)
  ControllerSign,     ///< controller.mu1_sign = "paper": the proof needs the convergent sign of (16)
};
inline constexpr std::array<std::pair<RegionStatus, std::string_view>, 9> kRegionStatusNames{
    {{RegionStatus::Certified, "certified"},
     {RegionStatus::NoDecomposition, "no_decomposition"},
     {RegionStatus::NotDominant, "not_dominant"},
     {RegionStatus::ReferenceUnstable, "reference_unstable"},
     {RegionStatus::BetaFails, "beta_fails"},
     {RegionStatus::KsFails, "ks_fails"},
     {RegionStatus::GuardExceeded, "guard_exceeded"},
     {RegionStatus::OriginOutside, "origin_outside"},
     {RegionStatus::ControllerSign, "controller_sign"}}};
constexpr const auto& enum_names(RegionStatus) { return kRegionStatusNames; }

/// Which limit sets the certified level c*.
enum class RegionLimit { None, Guard, Lyapunov };
inline constexpr std::array<std::pair<RegionLimit, std::string_view>, 3> kRegionLimitNames{
    {{RegionLimit::None, "none"}, {RegionLimit::Guard, "guard"}, {RegionLimit::Lyapunov, "lyapunov"}}};
constexpr const auto& enum_names(RegionLimit) { return kRegionLimitNames; }

/// How the max of V(0) over a sphere is obtained.
enum class RadiusMethod {
  SignPatterns,   ///< exact: 2ⁿ sign vectors × trust-region dual bound
  CauchySchwarz,  ///< bound: Σβ|e_i| ≤ ‖β‖₂‖e‖ (large n)
};
inline constexpr std::array<std::pair<RadiusMethod, std::string_view>, 2> kRadiusMethodNames{
    {{RadiusMethod::SignPatterns, "sign_patterns"}, {RadiusMethod::CauchySchwarz, "cauchy_schwarz"}}};
constexpr const auto& enum_names(RadiusMethod) { return kRadiusMethodNames; }

/// Where the β of the analysed controller comes from.
enum class BetaSource {
  Configured,  ///< gains.beta of the scenario (the paper's β in the presets)
  Margin,      ///< β_ii = beta_margin·β_required at the analysis point (not the paper's β)
};
inline constexpr std::array<std::pair<BetaSource, std::string_view>, 2> kBetaSourceNames{
    {{BetaSource::Configured, "configured"}, {BetaSource::Margin, "margin"}}};
constexpr const auto& enum_names(BetaSource) { return kBetaSourceNames; }

/// States up to which the max of V(0) over a sphere is exact (2ⁿ sign patterns).
inline constexpr int kMaxSignPatternStates = 16;
/// Box sample k draws from RandomStream(seed, kBoxStreamOffset + k), apart from the basin's
/// random directions, which use (seed, k).
inline constexpr std::uint64_t kBoxStreamOffset = std::uint64_t{1} << 32;

struct AttractionRegionOptions {
  /// ρ_f coefficients (c0, c1, ...) in ‖z‖; all zero: the paper's time-only disturbance.
  std::vector<double> rho_f = RegionSettings{}.rho_f;
  /// Relative bisection tolerance of the certified radius (and of ρ_f⁻¹).
  double radius_tolerance = 1e-10;

  /// Throws InputError naming the field (rho_f entries finite and ≥ 0, tolerance in (0, 0.1]).
  void validate() const;
};

/// V(0) as a function of e(0) (see the file comment), in the certificate's state order
/// (controller.state_order): value() takes e(0) permuted to it.
struct InitialLevel {
  Eigen::MatrixXd H0;          ///< I + GᵀS⁻¹G
  Eigen::VectorXd g0;          ///< GᵀS⁻¹N(0) − S⁻¹N_d(0)
  Eigen::VectorXd beta_Q;      ///< Q·β_ii (the weights of |e_i|)
  double c0 = 0.0;             ///< ½N(0)ᵀS⁻¹N(0) = V(0) at e(0) = 0
  Eigen::VectorXd H0_eigenvalues;  ///< ascending
  Eigen::MatrixXd H0_eigenvectors;

  /// V(0) at e(0) = e.
  double value(const Eigen::VectorXd& e) const;
};

/// The k_s-independent part of the certificate at one parameter point with one β.
struct RegionPoint {
  PointCertificate certificate;
  GuardBound guard;
  Eigen::VectorXd beta;          ///< diagonal of the β analysed (configured order)
  /// The first failing k_s-independent condition (Certified: all of decomposition, (21),
  /// Assumption 2, (33), the guard headroom hold).
  RegionStatus status = RegionStatus::NoDecomposition;
  std::string message;
  double guard_level = std::numeric_limits<double>::quiet_NaN();  ///< c_guard
  int guard_array = -1;          ///< the array i that sets c_guard (0-based)
  InitialLevel initial;          ///< valid when decomposed
  double eta1 = 0.0, eta2 = 0.0; ///< (43)
  double S_inv_norm = 0.0;       ///< ‖S⁻¹‖₂
  /// The radius at c* = c_guard (cached: with ρ_f = 0 it is the certified radius).
  double guard_radius = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd guard_radius_point;  ///< configured order
};

/// The certified set for one test at one k_s.
struct CertifiedSet {
  LyapunovTest test = LyapunovTest::Paper;
  RegionStatus status = RegionStatus::NoDecomposition;
  std::string message;
  RadiusMethod method = RadiusMethod::SignPatterns;
  double rho2 = std::numeric_limits<double>::quiet_NaN();         ///< ‖M‖₂
  double test_margin = std::numeric_limits<double>::quiet_NaN();  ///< (46): λ0 − ρ2²/(4λ_min); W: λ_min(W)
  double guard_level = std::numeric_limits<double>::quiet_NaN();  ///< c_guard
  double lyapunov_level = std::numeric_limits<double>::infinity();  ///< η1 s*² (+∞ for ρ_f = 0)
  double lyapunov_radius = std::numeric_limits<double>::infinity(); ///< s* in ‖z‖
  double standard_radius = std::numeric_limits<double>::infinity(); ///< √(η1/η2) s*, in ‖w(0)‖ (49)
  double level = std::numeric_limits<double>::quiet_NaN();        ///< c* = min of the two
  RegionLimit binding = RegionLimit::None;
  /// The certified radius of ‖e(0)‖ (NaN unless Certified).
  double radius = std::numeric_limits<double>::quiet_NaN();
  /// An e(0) with ‖e(0)‖ = radius where V(0) reaches c* (the direction that limits it), in
  /// the configured state order.
  Eigen::VectorXd boundary_point;
};

/// The scenario-constant data (the certifier's K and N_d samples, the reference
/// decomposition), built once; all methods are const and thread-safe.  The certificate is
/// computed in the scenario's state order (controller.state_order, model/state_order.hpp);
/// gains passed in and points handed back are in the configured order.
class AttractionRegionAnalyzer {
 public:
  /// Throws InputError for invalid options or a rank-deficient B̂.
  explicit AttractionRegionAnalyzer(const Scenario& scenario, const AttractionRegionOptions& options = {});
  /// A view of a prepared scenario (prepared with the default sampling, as PointCertifier
  /// requires): the same numbers as the analyzer of its scenario, without preparing it again.
  explicit AttractionRegionAnalyzer(std::shared_ptr<const PreparedScenario> prepared,
                                    const AttractionRegionOptions& options = {});

  /// The certificate ingredients at θ* (β_required etc.).
  PointCertificate certificate(const SjaParameters& theta_star) const;
  /// The k_s-independent part of the certified set at θ* for the controller with β (diagonal).
  RegionPoint prepare(const SjaParameters& theta_star, const Eigen::VectorXd& beta) const;
  /// The certified set for one test at k_s (diagonal).
  CertifiedSet certified_set(const RegionPoint& point, const Eigen::VectorXd& k_s, LyapunovTest test) const;

  /// The largest R with max_{‖e‖≤R} V(0) < level, and a boundary point (exact, see the file
  /// comment); NaN when V(0) at 0 is not below the level.
  std::pair<double, Eigen::VectorXd> radius_for_level(const InitialLevel& initial, double level,
                                                      RadiusMethod method) const;
  /// max of V(0) over the sphere ‖e‖ = R: an upper bound that equals the max up to rounding
  /// (sign patterns) or a Cauchy–Schwarz bound.
  double sphere_max(const InitialLevel& initial, double R, RadiusMethod method) const;

  /// ρ_f(s) = Σ c_k s^k.
  double rho_f(double s) const;
  bool has_rho_f() const { return has_rho_f_; }

  /// The scenario as analysed: in its state order (in_state_order).
  const Scenario& scenario() const { return scenario_; }
  const PointCertifier& certifier() const { return certifier_; }
  const AttractionRegionOptions& options() const { return options_; }
  RadiusMethod radius_method() const { return method_; }

 private:
  /// s with ρ_f(s) = target (+∞ when ρ_f stays below it), ρ_f(0) < target.
  double rho_f_inverse(double target) const;

  std::vector<int> order_;  ///< the configured state order
  Scenario scenario_;       ///< in its state order
  AttractionRegionOptions options_;
  PointCertifier certifier_;
  GuardBoundModel guard_model_;
  bool has_rho_f_ = false;
  RadiusMethod method_ = RadiusMethod::SignPatterns;
};

/// The points of the scenario's uncertainty box that the worst case is taken over: the 2^(2m)
/// vertices of the θ1 and θ2 ratio box (when 2m ≤ 16), then `samples` uniform points, point k
/// drawn from RandomStream(seed, kBoxStreamOffset + k).
struct BoxSamples {
  std::vector<SjaParameters> points;
  std::int64_t vertices = 0;
  std::int64_t uniform = 0;
  std::uint64_t seed = 0;
};
BoxSamples sample_parameter_box(const Scenario& scenario, int samples, std::uint64_t seed);

/// The minimum over the box samples of the certified radius for one test at one k_s.
struct BoxRegionResult {
  LyapunovTest test = LyapunovTest::Paper;
  /// Certified: every sample point has a certified set; otherwise the failure at `worst_index`.
  RegionStatus status = RegionStatus::NoDecomposition;
  std::string message;
  double radius = std::numeric_limits<double>::quiet_NaN();  ///< min over the samples (sampled)
  std::int64_t worst_index = -1;   ///< the sample with the smallest radius (or the worst failure)
  std::int64_t points = 0;
  std::int64_t certified_points = 0;
};

/// The minimum over prepared box points (parallel to `box.points`) of the radius for `test`.
/// Ranking: a point without a certified set is worse than any with one; among those, the
/// smaller guard headroom is worse.
BoxRegionResult box_region(const AttractionRegionAnalyzer& analyzer, const std::vector<RegionPoint>& prepared,
                           const Eigen::VectorXd& k_s, LyapunovTest test);

}  // namespace sjacert
