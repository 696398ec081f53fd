#pragma once
/// Settings of a run, apart from the physical scenario: how a closed loop is integrated
/// ([simulation]), how a Monte Carlo study is drawn and judged ([montecarlo]) and what a gain
/// optimization searches, minimises and respects ([optimize]).  A
/// configuration file may carry both sections beside the scenario (model/configuration.hpp);
/// the defaults below are the only place they are stated.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace sjacert {

/// rk4: classical RK4 at a fixed step.  dp54: Dormand–Prince 5(4), adaptive.  exponential:
/// ETD2RK at a fixed step with the loop's linear part integrated exactly, stable at any step for
/// a stiff (high-gain) loop (analysis/simulation/linear_split.hpp).  auto: rk4 when the step is
/// inside RK4's stability region of the loop's linear part over the θ1 box, else exponential.
enum class Integrator { Rk4, DormandPrince54, Exponential, Auto };
inline constexpr std::array<std::pair<Integrator, std::string_view>, 4> kIntegratorNames{
    {{Integrator::Rk4, "rk4"}, {Integrator::DormandPrince54, "dp54"}, {Integrator::Exponential, "exponential"},
     {Integrator::Auto, "auto"}}};
constexpr const auto& enum_names(Integrator) { return kIntegratorNames; }

/// Integration of one closed-loop simulation.
struct SimulationSettings {
  double horizon = 20.0;           ///< s
  Integrator integrator = Integrator::Rk4;
  double step = 1e-3;              ///< s, fixed step (rk4, exponential) and DP5(4) initial step
  double abs_tol = 1e-8;           ///< DP5(4)
  double rel_tol = 1e-6;           ///< DP5(4)
  double min_step = 1e-7;          ///< s, DP5(4): below this a step is forced (and counted)
  double record_interval = 1e-2;   ///< s between recorded samples of the time series
  double divergence_bound = 1e6;   ///< a state component beyond this counts as divergence
  /// Budget of integration steps.  A 20 s run at the default step takes 2·10⁴; the budget
  /// only stops runaway work (a tiny step or min_step), and the result says it stopped there.
  std::int64_t max_steps = 10'000'000;

  /// Throws InputError "where: simulation.<field> = <value>: <constraint>" for the first
  /// violated constraint (positive, finite values; step ≤ horizon; the fixed-step count
  /// horizon/step within max_steps).
  void validate(std::string_view where) const;
};

/// When one simulated case counts as converged.
struct ConvergenceCriterion {
  double tail_fraction = 0.1;  ///< the "tail" is the last fraction of the horizon
  double tolerance = 1e-2;     ///< converged iff max ‖e‖ over the tail is below this

  /// Throws InputError "where: <prefix>tail_fraction = ...: must lie in (0, 1]" (or
  /// <prefix>converged_tolerance) for the first violated constraint.
  void validate(std::string_view where, std::string_view prefix) const;
};

/// A Monte Carlo study: how many cases, from which seed, judged how.
struct MonteCarloSettings {
  /// The most cases one run holds: a study keeps one summary per case in memory (about 200
  /// bytes each), so this bounds it near 2 GB; larger studies are split by seed.
  static constexpr std::int64_t kMaxCases = 10'000'000;
  std::int64_t cases = 20;
  std::uint64_t seed = 1;
  ConvergenceCriterion criterion;

  void validate(std::string_view where) const;
};

/// The attraction-region study ([region], analysis/region/region_sweep.hpp): an optional
/// state-dependent disturbance bound for the Lyapunov argument, and how the simulated basin
/// and the parameter box are searched.
struct RegionSettings {
  /// Coefficients c0, c1, ... of ρ_f(s) = Σ_k c_k s^k, a bound ‖ḟ(x,t) − ḟ(x_m,t)‖ ≤ ρ_f(‖z‖)‖z‖
  /// of a disturbance that depends on the state (nonnegative, so ρ_f is nondecreasing).  The
  /// paper's gust depends on t only: ρ_f = 0.
  std::vector<double> rho_f{0.0};
  int directions = 16;               ///< basin search directions: the ± axes, then random ones
  std::uint64_t seed = 1;            ///< random direction k and box sample k use stream (seed, k)
  double relative_tolerance = 0.02;  ///< basin bisection stops at (upper − lower) ≤ this·upper
  double initial_radius = 0.1;       ///< first ‖e(0)‖ tried along a direction (state units)
  double max_radius = 1e3;           ///< search limit of the basin along a direction
  int box_samples = 256;             ///< uniform points of the parameter box beside its vertices
  /// RK4 steps one basin simulation may take.  At large k_s the stable step is small; a scale
  /// whose stable step needs more steps over the horizon is not simulated (and says so).
  std::int64_t max_run_steps = 40'000;

  void validate(std::string_view where) const;
};

/// Scale in which a positive variable is searched: log (default; equal steps are equal
/// ratios, natural for gains spanning decades) or linear.
enum class GainScale { Log, Linear };
inline constexpr std::array<std::pair<GainScale, std::string_view>, 2> kGainScaleNames{
    {{GainScale::Log, "log"}, {GainScale::Linear, "linear"}}};
constexpr const auto& enum_names(GainScale) { return kGainScaleNames; }

/// The k_s condition as a constraint: off, the paper's (46), or the quadratic-form test W ≻ 0.
enum class KsConstraint { Off, Paper, W };
inline constexpr std::array<std::pair<KsConstraint, std::string_view>, 3> kKsConstraintNames{
    {{KsConstraint::Off, "off"}, {KsConstraint::Paper, "paper"}, {KsConstraint::W, "w"}}};
constexpr const auto& enum_names(KsConstraint) { return kKsConstraintNames; }

/// The β bound (33) as a constraint, with the scenario's gust or with the gust switched off
/// (the gust's ζ is usually too large for any reasonable β).
enum class BetaConstraint { Off, WithGust, WithoutGust };
inline constexpr std::array<std::pair<BetaConstraint, std::string_view>, 3> kBetaConstraintNames{
    {{BetaConstraint::Off, "off"}, {BetaConstraint::WithGust, "with_gust"}, {BetaConstraint::WithoutGust, "without_gust"}}};
constexpr const auto& enum_names(BetaConstraint) { return kBetaConstraintNames; }

/// Where the certificate conditions are imposed: the nominal point θ* = θ̂, or the 2^m
/// corners of the training box of θ1 (a sample of the box, not a proof over it).
enum class CertificatePoints { Nominal, Corners };
inline constexpr std::array<std::pair<CertificatePoints, std::string_view>, 2> kCertificatePointsNames{
    {{CertificatePoints::Nominal, "nominal"}, {CertificatePoints::Corners, "corners"}}};
constexpr const auto& enum_names(CertificatePoints) { return kCertificatePointsNames; }

/// A closed range for every entry of one gain.
struct GainBounds {
  double min = 0.0;
  double max = 0.0;
};

/// What `sjacert optimize` searches, minimises and respects ([optimize]); how it searches
/// (algorithm, budget) is an option of the analysis (analysis/optimization/gain_optimization.hpp).
///
/// Cost (dimensionless: each term is relative to the start gains on the training set).  For
/// training case i, J_i = ∫‖e‖² dt over the horizon (= rms_error² · T);
///   tracking = Q_q( J_i / J_ref )           (a diverged case counts failure_cost·(2 − t_end/T),
///                                            an unconverged one adds unconverged_cost; capped
///                                            at failure_cost otherwise)
///   effort   = Q_q( peak|u|_i ) / u_ref,   voltage = Q_q( peak v_i ) / v_ref,
///   clipped  = Q_q( clipped_time_i / T )   (time the guard (6) clipped, as a fraction)
///   cost     = weight_tracking·tracking + weight_peak_u·effort + weight_peak_v·voltage
///              + weight_clipped·clipped
/// where Q_q is the q-quantile over the training cases (q = 1: the worst case) and J_ref,
/// u_ref, v_ref are those quantiles for the start gains (over its completed cases).  So the
/// start costs weight_tracking + weight_peak_u + weight_peak_v + weight_clipped·clipped.
struct OptimizeSettings {
  // --- variables: every diagonal entry of k_s and β, and γ
  /// Absent (the default): each entry g0 of the start gains is searched within
  /// [g0/bound_factor, g0·bound_factor], so that a scenario of any scale is searched around its
  /// own tuning (an entry g0 = 0 stays 0).  Given: the same absolute [min, max] for every
  /// entry of the gain; a start outside it is reported and stays a candidate (never moved).
  std::optional<GainBounds> k_s, beta, gamma;
  /// A factor 100 either side spans four decades around the start: wide enough for a retuning,
  /// narrow enough that the global stage samples the neighbourhood of the start densely.
  double bound_factor = 100.0;
  GainScale scale = GainScale::Log;
  /// Also search the guard margin ε_sat of (6), deg (the bounds must stay below every θ̂2).
  bool vary_epsilon_sat = false;
  GainBounds epsilon_sat{0.1, 5.0};
  /// Also search the allocation K = K0 + N Z (N: null space of B̂, as in `design`), every
  /// entry of Z within ±allocation_bound·max|K0|.  Searched linearly.
  bool vary_allocation = false;
  double allocation_bound = 2.0;

  // --- cost (see above)
  /// 0.9 by default rather than the worst case: the maximum of a sample grows with its size,
  /// so a worst case over the training set is not comparable with one over a larger validation
  /// set, while a quantile is.
  double quantile = 0.9;
  double weight_tracking = 1.0;
  double weight_peak_u = 0.1;    ///< doubling peak |u| costs a tenth of the start's tracking
  double weight_peak_v = 0.1;
  double weight_clipped = 1.0;   ///< per fraction of the horizon clipped
  double failure_cost = 1e3;     ///< a diverged case (units: the start's tracking quantile)
  double unconverged_cost = 10.0;  ///< added for a completed case that missed the criterion

  // --- constraints (each off unless set)
  /// Keep the certificate: each condition of the certificate summary that the start gains
  /// satisfy at every certificate point ((33) with and without the gust, (46), W ≻ 0, and
  /// ε > 0 of (21) when the allocation is searched) is imposed as a constraint, so that the
  /// best gains cannot give it away.  false: only the constraints below are imposed, and a
  /// condition the best gains lose makes the verdict "certificate lost".
  bool keep_certificate = true;
  std::optional<double> v_max;    ///< peak v ≤ v_max in every training case
  bool require_convergence = false;  ///< every training case converges
  KsConstraint ks_condition = KsConstraint::Off;
  BetaConstraint beta_condition = BetaConstraint::Off;
  CertificatePoints certificate_points = CertificatePoints::Nominal;
  /// The certified range p* (minors and dominance over Θ(p), which depends on K only) at
  /// least this.
  std::optional<double> min_p_star;

  // --- training and validation sets (case k of a set uses RandomStream(seed, k))
  std::int64_t train_cases = 32;
  std::uint64_t train_seed = 1;
  std::optional<double> train_deviation;     ///< symmetric ±d for θ1 and θ2; absent: the scenario's box
  std::int64_t validate_cases = 128;
  std::uint64_t validate_seed = 2;
  std::optional<double> validate_deviation;  ///< absent: the training box

  /// Throws InputError "where: optimize.<key> = <value>: <constraint>" for the first violated
  /// constraint.
  void validate(std::string_view where) const;
};

struct RunSettings {
  SimulationSettings simulation;
  MonteCarloSettings montecarlo;
  RegionSettings region;
  OptimizeSettings optimize;

  void validate(std::string_view where) const;
};

}  // namespace sjacert
