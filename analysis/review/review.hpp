#pragma once
/// The design review: the whole chain of sjacert on one configuration, in one call.
///
///   point      certification at θ* = θ̂: S·T, Assumption 3, (21), (33), (46) and W  (analysis/certificate/certification)
///   step       RK4 step stability of the simulations                            (analysis/simulation/step_stability)
///   box        worst cases over the configured box, p* and p*_β                  (analysis/box/envelope)
///   envelope   the sweep over the deviation p, with simulations per level       (analysis/box/envelope)
///   design     state orderings and allocations that enlarge p*, validated       (analysis/box/design)
///   montecarlo the Monte Carlo study and its failure probability                (analysis/simulation/monte_carlo,
///                                                                                analysis/simulation/failure_probability)
///   region     the attraction region versus k_s: certified radius and basin      (analysis/region/region_sweep)
///   optimization  gains optimized on training cases, validated on held-out ones (analysis/optimization/gain_optimization)
///   robustness the worst case found by search, the classical margins of the linear part and
///              the largest sample period and delay of a flight computer
///              (analysis/optimization/falsification, analysis/simulation/loop_margins,
///              analysis/simulation/sampled_robustness)
///
/// and one verdict per condition (holds / fails / not covered, with its guarantee), the
/// summary a reviewer reads first.  What each stage runs is a pure function of the
/// configuration and the depth (review_plan), so a second reviewer who re-runs the plan gets
/// the same numbers: every stage is deterministic (seeded, thread-count independent).
/// Identification needs measured data, which a configuration does not hold: it is reported as
/// not run (naming where the configured box came from) rather than left out, so the report
/// says what was not done.

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "analysis/certificate/certification.hpp"
#include "analysis/box/certify_box.hpp"
#include "analysis/box/design.hpp"
#include "analysis/box/envelope.hpp"
#include "analysis/simulation/failure_probability.hpp"
#include "analysis/optimization/falsification.hpp"
#include "analysis/optimization/gain_optimization.hpp"
#include "analysis/simulation/loop_margins.hpp"
#include "analysis/simulation/monte_carlo.hpp"
#include "analysis/simulation/sampled_robustness.hpp"
#include "analysis/region/region_sweep.hpp"
#include "analysis/simulation/step_stability.hpp"
#include "model/configuration.hpp"
#include "model/enum_names.hpp"

namespace sjacert {

/// How much work the review does.  Quick uses fewer samples, levels, evaluations and cases
/// (stated in the report) and finishes in seconds; Full is the review to sign.
enum class ReviewDepth { Full, Quick };
inline constexpr std::array<std::pair<ReviewDepth, std::string_view>, 2> kReviewDepthNames{
    {{ReviewDepth::Full, "full"}, {ReviewDepth::Quick, "quick"}}};
constexpr const auto& enum_names(ReviewDepth) { return kReviewDepthNames; }

enum class ReviewStage {
  Point, StepCheck, Box, Envelope, Design, MonteCarlo, Region, Optimization, Robustness, Identification };
inline constexpr std::array<std::pair<ReviewStage, std::string_view>, 10> kReviewStageNames{
    {{ReviewStage::Point, "point"},
     {ReviewStage::StepCheck, "step_check"},
     {ReviewStage::Box, "box"},
     {ReviewStage::Envelope, "envelope"},
     {ReviewStage::Design, "design"},
     {ReviewStage::MonteCarlo, "monte_carlo"},
     {ReviewStage::Region, "region"},
     {ReviewStage::Optimization, "optimization"},
     {ReviewStage::Robustness, "robustness"},
     {ReviewStage::Identification, "identification"}}};
constexpr const auto& enum_names(ReviewStage) { return kReviewStageNames; }

/// What every stage runs: derived from the configuration and the depth only.
struct ReviewPlan {
  ReviewDepth depth = ReviewDepth::Full;
  CertificationOptions certification;
  BoxAnalysisOptions box;
  PStarOptions p_star;
  EnvelopeOptions envelope;       ///< the sweep (with simulations per level)
  DesignOptions design;           ///< orderings, allocation search and its validation
  MonteCarloOptions monte_carlo;  ///< the study (series recorded for the figures)
  FailureProbabilityOptions failure;
  RegionSweepOptions region;      ///< the sweep of `sjacert region` with the [region] settings
  GainOptimizationOptions optimization;  ///< `sjacert optimize` with the [optimize] settings
  /// The robustness stage: `sjacert falsify --measure tail_error` (the Monte Carlo criterion's
  /// measure) with its defaults and the review's budget, and `sjacert margins`.
  FalsifyOptions falsification;
  LoopMarginsOptions margins;
  /// `sjacert robustness --cases N --bisections B` (full: its defaults; quick: kQuickSampledCases
  /// and kQuickSampledBisections).
  SampledRobustnessOptions sampled_data;
};

/// The plan of `depth` for a configuration.  Full: the envelope of `sjacert envelope`
/// (12 levels, 10⁵ samples) with 20 simulations per level, the design of `sjacert design`,
/// max(configured, 1000) Monte Carlo cases (0 of 1000 failed bounds the failure probability by
/// 0.3 % at 95 %), the region sweep of `sjacert region` (13 scales c in [1, 10⁶], the
/// configured region.directions) and the optimization of `sjacert optimize` (300 evaluations on
/// the configured training and validation sets).  Quick: 6 levels of 5000 samples with 5
/// simulations, a design search of 120 evaluations validated by 10 cases, the configured Monte
/// Carlo cases (the paper's 20), the region at c = 1 alone with at most kQuickRegionDirections
/// basin directions, and an optimization of kQuickOptimizationBudget evaluations on at most
/// kQuickTrainCases training and kQuickValidateCases validation cases.  The region and
/// optimization settings are ones that `sjacert region` (--ks-scale, --directions) and
/// `sjacert optimize` (--budget, --train-cases, --validate-cases) accept, so either command
/// reproduces the review's numbers on the same configuration (review.plan names the command).
/// Robustness: the falsification of `sjacert falsify --measure tail_error --budget N` with
/// N = kFullFalsifyBudget (quick: kQuickFalsifyBudget) and the margins of `sjacert margins`
/// (quick: --frequencies kQuickMarginFrequencies).
ReviewPlan review_plan(const Configuration& configuration, ReviewDepth depth);

/// The quick review's region: the configured gains (c = 1) and the first two directions (±e1).
inline constexpr int kQuickRegionDirections = 2;
/// The quick review's optimization: a few evaluations on a few cases (well under a second);
/// the numbers show the stage working, not an optimum.
inline constexpr int kQuickOptimizationBudget = 6;
inline constexpr std::int64_t kQuickTrainCases = 4;
inline constexpr std::int64_t kQuickValidateCases = 8;
/// The robustness stage's search for the worst case: simulations of `sjacert falsify` (a few
/// seconds of a 10 s bantam run in the full review, well under a second in the quick one).
inline constexpr int kFullFalsifyBudget = 60;
inline constexpr int kQuickFalsifyBudget = 12;
/// The quick review's margins: a coarser frequency grid (every crossover is still refined by
/// bisection, so the margins move little; the full review uses the default of `sjacert margins`).
inline constexpr int kQuickMarginFrequencies = 200;
/// The quick review's sampled-data search: a few cases, a coarse bisection.
inline constexpr std::int64_t kQuickSampledCases = 4;
inline constexpr int kQuickSampledBisections = 4;

/// The planned stages, in order, each with its estimated share of the run time.
std::vector<std::pair<ReviewStage, double>> review_stage_weights(const ReviewPlan& plan);

/// Stages run side by side (run_review), so successive reports may name different stages.
struct ReviewProgress {
  ReviewStage stage = ReviewStage::Point;
  int stage_index = 0;           ///< 0-based among the stages run
  int stages = 0;
  double stage_fraction = 0.0;   ///< of this stage, in [0, 1]
  double fraction = 0.0;         ///< of the whole review (planned cost), in [0, 1]; never decreases
  double elapsed = 0.0;          ///< s since the review started
  /// Estimated seconds left: the remaining share of the planned work at the speed so far.
  double seconds_left = 0.0;
};

struct ReviewOptions {
  ReviewDepth depth = ReviewDepth::Full;
  int threads = 0;                      ///< 0: every hardware thread; results do not depend on it
  std::set<ReviewStage> skip;           ///< stages not to run (their sections say "not run")
  /// Called at the start and end of each stage and as stages progress; from any thread, never
  /// concurrently.
  std::function<void(const ReviewProgress&)> progress;
  /// When set, the Monte Carlo stage streams its cases with their time series to it, slice by
  /// slice in case order, and keeps them without (MonteCarloOptions::series_sink): the series in
  /// memory are one slice's whatever the number of cases, and the numbers are the same bits.
  std::function<void(std::span<const MonteCarloCase>)> monte_carlo_series;

  /// Refuses a negative thread count (InputError naming the field).
  void validate() const;
};

/// One line of the verdict summary.
enum class VerdictStatus { Holds, Fails, NotCovered };
inline constexpr std::array<std::pair<VerdictStatus, std::string_view>, 3> kVerdictStatusNames{
    {{VerdictStatus::Holds, "holds"}, {VerdictStatus::Fails, "fails"}, {VerdictStatus::NotCovered, "not_covered"}}};
constexpr const auto& enum_names(VerdictStatus) { return kVerdictStatusNames; }

/// The kind of guarantee behind a verdict (README "Methods and what each guarantees").
enum class GuaranteeKind { Exact, Verified, Optimized, Sampled, None };
inline constexpr std::array<std::pair<GuaranteeKind, std::string_view>, 5> kGuaranteeKindNames{
    {{GuaranteeKind::Exact, "exact"},
     {GuaranteeKind::Verified, "verified"},
     {GuaranteeKind::Optimized, "optimized"},
     {GuaranteeKind::Sampled, "sampled"},
     {GuaranteeKind::None, "none"}}};
constexpr const auto& enum_names(GuaranteeKind) { return kGuaranteeKindNames; }

enum class ReviewCondition {
  Decomposition,      ///< S·T exists at θ̂ (Lemma 1, (20))
  Assumption3,        ///< leading minors of X(λ) > 0 over the configured box
  Dominance,          ///< ε > 0 at θ̂, (21)
  BetaBound,          ///< β_ii > β_required at θ̂, (33)
  KsCondition,        ///< (46) at θ̂
  WTest,              ///< W ≻ 0 at θ̂
  BoxDominance,       ///< minors and ε > 0 over the configured box (p*)
  BoxBeta,            ///< the β bound over the configured box (p*_β)
  BoxKs,              ///< (46) at the configured k_s over the box: interval branch and bound (box stage)
  GuardClipping,      ///< the guard (6) never clips in the Monte Carlo study
  MonteCarlo,         ///< every Monte Carlo case converges
  PhysicalLimits,     ///< the Monte Carlo peaks of u and v within sja.u_limit and sja.v_limit
  StepStability,      ///< the RK4 step is stable for the closed loop's linear part
  SampledData,        ///< every case converges with the configured sample period and delay (with the largest ones)
  Region,             ///< a certified attraction region (48)–(49) for the configured gains
  Optimization,       ///< gain optimization: the start's certificate kept, no worse than the start on validation
  Falsification,      ///< the worst case found by search still converges by the Monte Carlo criterion
  LoopMargins,        ///< the linear loop (sign term removed) is stable at θ̂ and every evaluated corner
  Identification,     ///< SJA parameter identification
};
inline constexpr std::array<std::pair<ReviewCondition, std::string_view>, 19> kReviewConditionNames{
    {{ReviewCondition::Decomposition, "decomposition"},
     {ReviewCondition::Assumption3, "assumption3"},
     {ReviewCondition::Dominance, "dominance"},
     {ReviewCondition::BetaBound, "beta_bound"},
     {ReviewCondition::KsCondition, "ks_condition"},
     {ReviewCondition::WTest, "w_test"},
     {ReviewCondition::BoxDominance, "box_dominance"},
     {ReviewCondition::BoxBeta, "box_beta"},
     {ReviewCondition::BoxKs, "box_ks"},
     {ReviewCondition::GuardClipping, "guard_clipping"},
     {ReviewCondition::MonteCarlo, "monte_carlo"},
     {ReviewCondition::PhysicalLimits, "physical_limits"},
     {ReviewCondition::StepStability, "step_stability"},
     {ReviewCondition::SampledData, "sampled_data"},
     {ReviewCondition::Region, "region"},
     {ReviewCondition::Optimization, "optimization"},
     {ReviewCondition::Falsification, "falsification"},
     {ReviewCondition::LoopMargins, "loop_margins"},
     {ReviewCondition::Identification, "identification"}}};
constexpr const auto& enum_names(ReviewCondition) { return kReviewConditionNames; }

struct ConditionVerdict {
  ReviewCondition condition = ReviewCondition::Decomposition;
  std::string title;           ///< "dominance (21) at theta_hat"
  std::string equation;        ///< "(21)", "Lemma 1, (20)", ...
  VerdictStatus status = VerdictStatus::NotCovered;
  GuaranteeKind guarantee = GuaranteeKind::None;
  std::string guarantee_text;  ///< "exact (algebraic)", "sampled (1000 cases, seed 1)", ...
  std::string value_name;      ///< what `value` is, e.g. "epsilon"
  double value = 0.0;          ///< the deciding number (NaN when there is none)
  std::string value_text;      ///< the number as the summary shows it
  std::string message;         ///< one line: why it holds, fails or is not covered
};

/// Wall-clock time of one stage.
struct StageTiming {
  ReviewStage stage = ReviewStage::Point;
  double seconds = 0.0;
};

/// Results of the box stage (the numbers of `sjacert certify`).
/// The box stage: `sjacert certify` on the configured box.
using BoxReview = BoxCertification;

/// Results of the robustness stage: what a flight computer's implementer asks beyond the proof.
/// Each part is its own command's result; a further part (e.g. a sampled-data implementation's
/// largest sample period and delay) is one more member here, one more block of the certificate's
/// results.robustness and one more sub-section of the report's robustness section.
struct RobustnessReview {
  FalsifyResult falsification;  ///< `sjacert falsify`: the worst case found by search
  LoopMarginsResult margins;    ///< `sjacert margins`: the linear part's classical margins
  SampledRobustnessResult sampled_data;  ///< `sjacert robustness`: the largest sample period and delay
};

struct ReviewResult {
  Configuration configuration;
  ReviewPlan plan;
  std::set<ReviewStage> skipped;                 ///< stages not run on request
  /// Stages the scenario rules out, with the reason (e.g. more arrays than the interval box
  /// analysis takes): not run, and their verdicts say why.
  std::map<ReviewStage, std::string> not_run;
  std::optional<CertificationResult> point;      ///< at θ̂
  std::optional<StepStabilityResult> step;
  std::optional<BoxReview> box;
  std::optional<EnvelopeResult> envelope;
  std::optional<DesignResult> design;
  std::optional<MonteCarloResult> monte_carlo;
  std::optional<FailureProbability> failure;     ///< of the Monte Carlo study
  std::optional<RegionSweepResult> region;       ///< the attraction region versus k_s
  std::optional<GainOptimizationResult> optimization;
  std::optional<RobustnessReview> robustness;
  std::vector<ConditionVerdict> verdicts;        ///< the summary, in ReviewCondition order
  std::vector<StageTiming> timings;
  double total_seconds = 0.0;
  int threads = 0;                               ///< threads used (does not change a number)
};

/// Runs the plan of options.depth on the configuration.  Throws InputError for an invalid
/// configuration (as the commands do); every mathematical outcome is a verdict.
ReviewResult run_review(const Configuration& configuration, const ReviewOptions& options = {});

/// The verdict summary of a review's results, one per ReviewCondition in order (run_review
/// fills ReviewResult::verdicts with it).  A stage that did not run gives "not covered".
std::vector<ConditionVerdict> review_verdicts(const ReviewResult& review);

/// Whether a stage's analysis exists in this build: every one does.  Identification is not run
/// by the review (it needs measured data); its section and verdict say "not run" and name the
/// command that runs it.
bool review_stage_available(ReviewStage stage);

}  // namespace sjacert
