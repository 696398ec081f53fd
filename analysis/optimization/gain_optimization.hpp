#pragma once
/// Gain optimization validated by simulation on held-out cases (issue 9).
///
/// Problem.  Variables: the diagonals of k_s and β and γ of (16) (optionally the guard margin
/// ε_sat of (6) and the allocation K = K0 + N Z of `design`), each within the bounds of
/// [optimize] (model/run_settings.hpp): by default a factor optimize.bound_factor either side
/// of the start gains, in log scale by default.  Objective: the robust tracking
/// cost of analysis/optimization/gain_cost.hpp over a training set of Monte Carlo cases (the box of the
/// scenario or ±train_deviation, seed train_seed), every case simulated in parallel by
/// run_monte_carlo inside each evaluation.  Constraints, each optional, as c_j ≤ 0 with c_j
/// scaled to about [−1, 1]:
///   peak_v       (peak v − v_max)/max(peak v, v_max), worst training case;
///   convergence  max_i log10(tail_i/tolerance), a failed case counting
///                log10(divergence_bound/tolerance) + (1 − t_end/T);
///   ks           (46): (ρ2²/(4λ_min(k_s)) − λ0)/max(·, λ0);  W: −λ_min(W)/(|λ_min(W)| + λ0),
///                the worst over the certificate points;
///   beta         (33): (β_required − min β_ii)/max(β_required, min β_ii), worst point;
///   p_star       (min_p_star − p*)/min_p_star;
///   dominance    −ε/(1 + |ε|), the worst over the certificate points (kept only: see below).
/// Requested constraints are those of the configuration; with optimize.keep_certificate (the
/// default) every certificate condition that the start satisfies at every certificate point
/// ((33) with and without the gust, (46), W ≻ 0, and ε > 0 when K is searched) is kept as a
/// constraint too.  The certificate conditions are strict inequalities: c = 0 counts as
/// violated, so that a feasible tuning satisfies each of them exactly as the summary counts it.
/// At a certificate point where X = ΩK has no S·T factorization (or ε ≤ 0) the k_s and β
/// conditions are undefined and count as c = 1.  The certificate points are θ̂ (nominal: the
/// conditions there are exact, the β bound samples N_d in time) or the 2^m corners of the
/// training box of θ1 (sampled: corners are not a proof over the box).  p* (minors and dominance
/// over Θ(p), EnvelopeAnalyzer / p_star_dominance) depends on K only: when K is not searched it
/// is one verified number, decided once; when it is, the search uses the cheap vertex estimate
/// of `design` and the final K is verified.
///
/// Search.  NLopt through solvers/global_minimize: a global stage then a local polish (from the
/// best of the global stage and of the start gains, which are always evaluated first), with an
/// explicit evaluation budget, tolerances and seed; constraints natively (ISRES, COBYLA) or by
/// the augmented Lagrangian.  The objective is deterministic (case k of the training set always
/// draws RandomStream(train_seed, k)), so the same seeds give bit-identical gains for any
/// thread count.  The start is a candidate of the search: the best tuning is the start unless
/// an evaluated tuning is feasible and strictly better on the training set (lower cost, or
/// feasible where the start violates a requested constraint); a start outside explicit bounds
/// stays a candidate too (the search explores the box from its projection).
///
/// Validation.  The start gains and the best gains are both simulated on an independent
/// validation set (validate_seed ≠ train_seed, validate_cases cases, optionally a larger box)
/// and their costs compared with the same scales: the result says when the best gains do worse
/// on validation than on training (over-fitting) and when they do worse than the start.
///
/// Certificate.  Which certificate conditions hold is summarised for both tunings; a condition
/// the start satisfies and the best tuning does not is listed in certificate_lost, and the
/// verdict is then CertificateLost whatever the costs (possible only with keep_certificate off).

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "analysis/optimization/gain_cost.hpp"
#include "analysis/simulation/monte_carlo.hpp"
#include "analysis/simulation/simulation.hpp"
#include "model/run_settings.hpp"
#include "model/scenario.hpp"
#include "solvers/global_minimize.hpp"

namespace sjacert {

/// The stage a progress report comes from.
enum class GainOptimizationStage { Start, Certificate, Search, Validation };
inline constexpr std::array<std::pair<GainOptimizationStage, std::string_view>, 4> kGainOptimizationStageNames{
    {{GainOptimizationStage::Start, "start"},
     {GainOptimizationStage::Certificate, "certificate"},
     {GainOptimizationStage::Search, "search"},
     {GainOptimizationStage::Validation, "validation"}}};
constexpr const auto& enum_names(GainOptimizationStage) { return kGainOptimizationStageNames; }

struct GainOptimizationProgress {
  GainOptimizationStage stage = GainOptimizationStage::Start;
  int evaluations = 0;        ///< training-set evaluations so far (the start is the first)
  int budget = 0;             ///< the most the search can make
  double best_cost = 0.0;     ///< of the best point so far (feasible points first)
  double best_violation = 0.0;  ///< max(0, max_j c_j) at that point (0: feasible)
  int validation_done = 0;    ///< validation studies finished (of 2)
  /// From the Certificate stage on (measured wall time): the start's certificate (its point
  /// data and the verified p*, an interval branch and bound whose cost grows with the arrays) ...
  double certificate_seconds = 0.0;
  /// ... which the best tuning repeats at the end when the allocation is searched;
  bool certificate_repeated = false;
  /// ... and what every further evaluation adds to its training study (point data and the
  /// vertex p* estimate when the allocation is searched; 0 otherwise).
  double evaluation_certificate_seconds = 0.0;
};

/// The time the rest of the run takes: the evaluations left, each of evaluation_seconds (a
/// training study of study_seconds plus its certificate work), the two validation studies (each
/// validate/train training studies) and, when the allocation is searched, the best's
/// certificate (p.certificate_seconds again).
double estimated_seconds_left(const GainOptimizationProgress& p, double study_seconds, double evaluation_seconds,
                              std::int64_t train_cases, std::int64_t validate_cases);

struct GainOptimizationOptions {
  OptimizeSettings problem;        ///< bounds, weights, constraints and case sets ([optimize])
  SimulationSettings simulation;   ///< how every case is integrated ([simulation])
  ConvergenceCriterion criterion;  ///< when a case converges ([montecarlo])

  /// A global stage then a local polish.  CRS2 (seeded controlled random search) explores the
  /// log box better than DIRECT-L on a budget of a few hundred evaluations in 7 or more
  /// dimensions; BOBYQA's quadratic models polish a smooth cost in few evaluations.
  GlobalAlgorithm global = GlobalAlgorithm::Crs2;
  LocalAlgorithm local = LocalAlgorithm::Bobyqa;
  /// Objective evaluations in total, the start included (each simulates the training set).
  /// 300 × 32 cases takes about two minutes on two cores (README, `optimize`).
  int budget = 300;
  double global_share = 0.6;  ///< of the budget for the global stage (the rest polishes)
  /// Polish stops when a step changes every search coordinate by less than this (in log scale
  /// 1e-4 is a relative change of 0.01 % of a gain) or the cost by less than ftol_rel.
  double xtol_abs = 1e-4;
  double ftol_rel = 1e-6;
  /// First polish step, as a fraction of each side of the search box.
  double initial_step = 0.05;
  std::uint64_t seed = 1;  ///< NLopt's generator (CRS2, ISRES); the case sets have their own seeds
  int threads = 0;         ///< simulations in parallel; 0: every hardware thread; no effect on results
  /// The best tuning's relative gap validation/training − 1 above the start's by more than this
  /// counts as over-fitting (sampling noise alone moves a 0.9-quantile of 32 cases by a few
  /// per cent).
  double overfit_tolerance = 0.05;
  /// Called after the start evaluation, after each search evaluation and after each
  /// validation study, from the calling thread.
  std::function<void(const GainOptimizationProgress&)> progress;

  /// Throws InputError naming the option (or [optimize] key) and its value for the first
  /// violated constraint, including those that depend on the scenario (ε_sat bounds below θ̂2).
  void validate(const Scenario& scenario) const;
};

/// Options from the run settings of a configuration.
GainOptimizationOptions gain_optimization_options(const RunSettings& run);

/// One controller tuning: what the optimizer varies.
struct Tuning {
  Gains gains;
  double epsilon_sat = 0.0;
  Eigen::MatrixXd K;  ///< the allocation used (m×n)
  Eigen::MatrixXd Z;  ///< its null-space coordinates (empty when the allocation is not searched)
};

enum class ConstraintKind {
  PeakVoltage,
  Convergence,
  Dominance,        ///< ε > 0 (21) at the certificate points
  KsPaper,          ///< (46)
  KsW,              ///< W ≻ 0
  BetaWithGust,     ///< (33), the scenario's gust
  BetaWithoutGust,  ///< (33), the gust off
  PStar
};
inline constexpr std::array<std::pair<ConstraintKind, std::string_view>, 8> kConstraintKindNames{
    {{ConstraintKind::PeakVoltage, "peak_v"},
     {ConstraintKind::Convergence, "convergence"},
     {ConstraintKind::Dominance, "dominance"},
     {ConstraintKind::KsPaper, "ks_paper"},
     {ConstraintKind::KsW, "ks_w"},
     {ConstraintKind::BetaWithGust, "beta_with_gust"},
     {ConstraintKind::BetaWithoutGust, "beta_without_gust"},
     {ConstraintKind::PStar, "p_star"}}};
constexpr const auto& enum_names(ConstraintKind) { return kConstraintKindNames; }

/// Why a constraint is imposed: the configuration asks for it, or the start satisfies that
/// certificate condition and optimize.keep_certificate keeps it.
enum class ConstraintOrigin { Requested, Kept };
inline constexpr std::array<std::pair<ConstraintOrigin, std::string_view>, 2> kConstraintOriginNames{
    {{ConstraintOrigin::Requested, "requested"}, {ConstraintOrigin::Kept, "kept"}}};
constexpr const auto& enum_names(ConstraintOrigin) { return kConstraintOriginNames; }

/// One selected constraint, c ≤ 0, at the start and at the best tuning (training set).
struct ConstraintValue {
  ConstraintKind kind = ConstraintKind::PeakVoltage;
  ConstraintOrigin origin = ConstraintOrigin::Requested;
  std::string description;  ///< e.g. "peak v <= 40 in every training case"
  std::string guarantee;    ///< of the values, e.g. "sampled (32 training cases, seed 1)"
  double start = 0.0;
  double best = 0.0;
};

/// A condition of the certificate summary (CertificateSummary), for the list of those lost.
enum class CertificateCondition { Decomposition, Dominance, BetaWithGust, BetaWithoutGust, KsPaper, KsW, PStar };
inline constexpr std::array<std::pair<CertificateCondition, std::string_view>, 7> kCertificateConditionNames{
    {{CertificateCondition::Decomposition, "decomposition"},
     {CertificateCondition::Dominance, "dominance"},
     {CertificateCondition::BetaWithGust, "beta_with_gust"},
     {CertificateCondition::BetaWithoutGust, "beta_without_gust"},
     {CertificateCondition::KsPaper, "ks_paper"},
     {CertificateCondition::KsW, "ks_w"},
     {CertificateCondition::PStar, "p_star"}}};
constexpr const auto& enum_names(CertificateCondition) { return kCertificateConditionNames; }

/// The condition in words with its equation, e.g. "(33) with the gust".
std::string_view certificate_condition_label(CertificateCondition condition);

/// The range of one searched gain entry (k_s, β, γ, ε_sat) in its own units.
struct VariableRange {
  std::string name;  ///< "k_s[1]", "beta[2]", "gamma", "epsilon_sat"
  double start = 0.0;
  double min = 0.0, max = 0.0;
  /// Where the bounds come from: the key ("optimize.k_s_bounds") or "start/100 .. start*100".
  std::string source;
  bool fixed() const { return min == max; }
};

/// Which certificate conditions hold for one tuning, at the nominal point and (when the
/// constraints use them) at the corners of the training box.
struct CertificateSummary {
  int points = 0;             ///< points examined (1: nominal)
  int decomposition = 0;      ///< points where X = ΩK has an S·T factorization (Lemma 1)
  int dominance = 0;          ///< ... and ε > 0 (21)
  int beta_with_gust = 0;     ///< ... and every β_ii > (ζ_Nd1 + ζ_Ṅd1/γ)/ε (33), gust on
  int beta_without_gust = 0;  ///< ... the same with the gust off
  int ks_paper = 0;           ///< (46)
  int ks_W = 0;               ///< W ≻ 0
  double beta_required_with_gust = 0.0;     ///< worst (largest) over the points; +∞ if undefined
  double beta_required_without_gust = 0.0;
  double ks_margin = 0.0;     ///< worst λ0 − ρ2²/(4λ_min(k_s)) over the points
  double W_min_eig = 0.0;     ///< worst λ_min(W)
  std::string guarantee;      ///< e.g. "exact (algebraic) at the nominal point; ζ by proven bounds in time"
  /// p* of minors and dominance for this K (verified, interval branch and bound), when computed.
  std::optional<double> p_star;
  std::string p_star_guarantee;
};

/// One (evaluation, cost) of the search: the best feasible cost so far after each evaluation.
struct SearchRecord {
  int evaluation = 0;
  double cost = 0.0;        ///< this evaluation
  double violation = 0.0;   ///< max(0, max_j c_j) at this evaluation
  double best_cost = 0.0;   ///< best so far (feasible first)
  double best_violation = 0.0;
};

enum class GainOptimizationStatus {
  Improved,           ///< feasible, and better than the start on the validation set (or the start infeasible)
  NoImprovement,      ///< the search found nothing better than the start on the training set
  WorseOnValidation,  ///< feasible on training, but worse than the start on the validation set
  Infeasible,         ///< no evaluated tuning met the constraints (the best is the start)
  CertificateLost     ///< the best tuning fails a certificate condition the start satisfies
};
inline constexpr std::array<std::pair<GainOptimizationStatus, std::string_view>, 5> kGainOptimizationStatusNames{
    {{GainOptimizationStatus::Improved, "improved"},
     {GainOptimizationStatus::NoImprovement, "no_improvement"},
     {GainOptimizationStatus::WorseOnValidation, "worse_on_validation"},
     {GainOptimizationStatus::Infeasible, "infeasible"},
     {GainOptimizationStatus::CertificateLost, "certificate_lost"}}};
constexpr const auto& enum_names(GainOptimizationStatus) { return kGainOptimizationStatusNames; }

/// How the best tuning's validation cost compares with its training cost.  The relative gap
/// (validation/training − 1) of the start, which was not fitted to the training cases, measures
/// how much the two sets differ; the best tuning over-fits when its gap exceeds the start's by
/// more than overfit_tolerance.
enum class GeneralizationVerdict {
  Consistent,  ///< gap(best) ≤ gap(start) + overfit_tolerance
  Overfit      ///< over-fitting to the training cases (or a validation box harder for it)
};
inline constexpr std::array<std::pair<GeneralizationVerdict, std::string_view>, 2> kGeneralizationVerdictNames{
    {{GeneralizationVerdict::Consistent, "consistent"}, {GeneralizationVerdict::Overfit, "overfit"}}};
constexpr const auto& enum_names(GeneralizationVerdict) { return kGeneralizationVerdictNames; }

struct GainOptimizationResult {
  GainOptimizationStatus status = GainOptimizationStatus::Infeasible;
  std::string message;
  GeneralizationVerdict generalization = GeneralizationVerdict::Consistent;
  std::string generalization_message;  ///< the comparison in one sentence

  Tuning start, best;
  std::vector<std::string> variable_names;  ///< of the search coordinates, e.g. "log(k_s[1])"
  std::vector<VariableRange> ranges;        ///< of the gain entries (the Z coordinates aside)
  /// Coordinates where the start lies outside the bounds: the search explores the box from the
  /// start's projection, and the start itself stays a candidate (it is never moved).
  std::vector<std::string> start_outside_bounds;
  /// Coordinates where the best tuning sits on a bound: the optimum may lie beyond the box.
  std::vector<std::string> best_at_bounds;
  CostScales scales;                         ///< the start's training quantiles

  DeviationBox train_box, validate_box;
  CaseSetCost training_start, training_best;      ///< sampled (train_cases, train_seed)
  CaseSetCost validation_start, validation_best;  ///< sampled (validate_cases, validate_seed)
  std::vector<ConstraintValue> constraints;       ///< the selected ones, in ConstraintKind order
  CertificateSummary certificate_start, certificate_best;
  /// Conditions the start satisfies at every certificate point and the best tuning does not
  /// (p*: at least min_p_star); non-empty only with status CertificateLost.
  std::vector<CertificateCondition> certificate_lost;

  GlobalMinimizeResult search;  ///< the NLopt run (evaluations exclude the start)
  int evaluations = 0;          ///< training-set evaluations, the start included
  std::vector<SearchRecord> history;
  GainOptimizationOptions options;  ///< as used (progress callback removed)

  /// The validation case with the largest ∫‖e‖² dt for the start gains, simulated again with its
  /// time series recorded for the start and for the best tuning (the figure "before/after").
  std::int64_t replay_case = -1;
  SimulationResult replay_start, replay_best;
};

/// Optimizes the gains of `scenario` as described at the top.  Throws InputError for invalid
/// options; an infeasible problem or a worse validation is a status, not an exception.
GainOptimizationResult optimize_gains(const Scenario& scenario, const GainOptimizationOptions& options);

/// The scenario with a tuning applied (gains, ε_sat, allocation).
Scenario apply_tuning(const Scenario& scenario, const Tuning& tuning);

/// The tuning of a scenario as given (its gains, ε_sat and allocation).
Tuning scenario_tuning(const Scenario& scenario);

/// The simulations and the cost of one objective evaluation, constraints aside: the training
/// study of `tuning` and its cost with `scales` (what each step of the search costs).
CaseSetCost training_cost(const Scenario& scenario, const GainOptimizationOptions& options, const Tuning& tuning,
                          const CostScales& scales);

/// The Monte Carlo options of a case set of the optimization: `cases` cases from `seed`, the
/// box ±deviation (or the scenario's box when absent), integrated and judged as in options.
MonteCarloOptions case_set_options(const Scenario& scenario, const GainOptimizationOptions& options,
                                   std::int64_t cases, std::uint64_t seed, const std::optional<double>& deviation);

}  // namespace sjacert
