#pragma once
/// The uncertainty envelope (issue 4): the worst case of the certification quantities over a
/// box of actuator parameters, the largest certified deviation p*, and the sweep over p.
///
/// The box.  Θ(p) = { θ* : θ1_i*/θ̂1_i ∈ [1 − p·w⁻_i, 1 + p·w⁺_i] } (one common p; the
/// weights w± default to 1, giving the symmetric ±p box; θ2 ranges by the same p — it matters
/// only for simulation, since θ2 does not enter Ω = B·diag(λ), PAPER-NOTES §1).  In λ = θ1*/θ̂1
/// coordinates the box is [1 − p w⁻, 1 + p w⁺].
///
/// Quantities and conditions (every one over the whole box):
///   minors:     min_k det X_{1:k,1:k}(λ) > 0                  (Lemma 1 / Assumption 3)
///   dominance:  ε(λ) = min_i m_i(λ) > 0, (21)                  (requires the minors)
///   beta:       β_min > β_required(λ) = (ζ_Nd1 + ζ_Ṅd1/γ)/ε, (33); β_min = min_i β_ii, since
///               (33) must hold for every diagonal entry.
///
/// Methods, each with its guarantee label:
///   "corners"   — the 2^m vertices (floating point).  Exact for the minors (each leading minor
///                 of B·diag(λ)·K is multilinear in λ by Cauchy–Binet, so its minimum over a box
///                 is at a vertex); for ε and β_required (rational in λ) only a vertex estimate.
///   "optimized" — NLopt global search (DIRECT-L) then a local polish (solvers/global_minimize);
///                 an attained value, no proof of global optimality.
///   "verified"  — branch and bound with interval arithmetic (solvers/interval_ldu,
///                 solvers/branch_and_bound): a bound proven for every λ in the box (for the
///                 minors: the Cauchy–Binet vertex minimum evaluated in interval arithmetic).
///                 For β_required the bound is rigorous over the parameter box but the sup over
///                 time uses the N_d samples of analysis/disturbance_bounds (sampled in time).
///                 Either the condition is proven or a concrete counterexample point is
///                 returned (or, rarely, the box budget runs out: "undecided").

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "analysis/disturbance_bounds.hpp"
#include "analysis/fast_zeta.hpp"
#include "model/run_settings.hpp"
#include "model/scenario.hpp"
#include "solvers/global_minimize.hpp"

namespace sjacert {

/// Θ(p) in λ coordinates.
struct ParameterBox {
  double p = 0.0;                   ///< the common deviation
  Eigen::VectorXd lambda_lo;        ///< 1 − p w⁻ (m)
  Eigen::VectorXd lambda_hi;        ///< 1 + p w⁺ (m)
  RelativeBounds theta2_deviation;  ///< θ2*/θ̂2 bounds (simulation only)
};

/// Shape of the box: relative weights of the lower and upper deviation per array; empty means
/// all ones (the symmetric box).
struct BoxShape {
  Eigen::VectorXd minus;
  Eigen::VectorXd plus;
};

/// Θ(p) for a scenario.  Throws InputError when p < 0, a weight is negative, or p·w⁻ ≥ 1
/// (a non-positive θ1*).
ParameterBox deviation_box(const Scenario& scenario, double p, const BoxShape& shape = {});

/// The scenario's own box, [1 − d_i, 1 + d_i] with d = uncertainty.theta1_deviation;
/// p = max_i d_i.
ParameterBox scenario_box(const Scenario& scenario);

enum class BoxMethod { Corners, Optimized, Verified };
enum class BoxQuantity { MinLeadingMinor, Epsilon, BetaRequired };

const char* to_string(BoxMethod method);
const char* to_string(BoxQuantity quantity);
/// Name of the condition a quantity decides: "minors", "dominance", "beta".
const char* condition_name(BoxQuantity quantity);

/// The worst case of one quantity over a box by one method.
struct BoxWorstCase {
  BoxQuantity quantity = BoxQuantity::Epsilon;
  BoxMethod method = BoxMethod::Corners;
  /// corners / optimized: the worst value found (attained at `at`).
  /// verified: the proven bound — a lower bound for the minors and ε, an upper bound for
  /// β_required (−∞ / +∞ when a counterexample makes the quantity undefined there).
  double worst = 0.0;
  /// verified: the value attained at `at` (the other end of the bracket); else = worst.
  double attained = 0.0;
  Eigen::VectorXd at;   ///< λ of the worst point found
  /// The condition holds at every point examined (corners/optimized) or is proven over the whole
  /// box (verified).
  bool holds = false;
  /// A point where the condition fails was found (`at`); for verified, the failure is proven
  /// in interval arithmetic at that point.
  bool counterexample = false;
  bool undecided = false;  ///< verified only: budget exhausted before a proof or a counterexample
  long evaluations = 0;    ///< corners: vertices; optimized: objective calls; verified: boxes
  std::string guarantee;   ///< label, e.g. "verified (interval B&B, 1234 boxes)"
  std::string message;
};

struct BoxAnalysisOptions {
  bool corners = true;
  bool optimized = true;
  bool verified = true;
  bool beta = true;  ///< also β_required (needs the N_d samples)
  GlobalMinimizeOptions optimizer;
  /// Verified minimisation stops when the bracket [proven bound, attained value] is this
  /// narrow (absolute, for ε; the margins are O(1) quantities, ε = 1 at X = I).
  double epsilon_tolerance = 1e-6;
  /// Relative bracket width for the verified β_required maximum.
  double beta_relative_tolerance = 1e-4;
  /// Box budget of one verified branch and bound (deterministic; no time limit).
  long max_boxes = 400'000;
};

struct BoxAnalysis {
  ParameterBox box;
  std::vector<BoxWorstCase> minors;   ///< one entry per method run, in the order C, O, V
  std::vector<BoxWorstCase> epsilon;
  std::vector<BoxWorstCase> beta;     ///< empty when !options.beta
  double beta_given = 0.0;            ///< β_min = min_i β_ii
  bool verified_minors = false;       ///< proven over the whole box
  bool verified_dominance = false;
  bool verified_beta = false;
  bool certified = false;             ///< all three proven (beta only when analysed)
  std::string message;
};

/// The condition tested by p* and by verify().
enum class BoxCondition {
  Dominance,  ///< minors > 0 and ε > 0
  Beta        ///< minors > 0, ε > 0 and β_min > β_required
};

enum class VerifyStatus { Proved, Counterexample, Undecided };

struct VerifyResult {
  VerifyStatus status = VerifyStatus::Undecided;
  std::string message;
  Eigen::VectorXd counterexample;  ///< λ where the condition fails (proven), when Counterexample
  std::string failing;             ///< "minors" / "dominance" / "beta"
  long boxes = 0;
};

struct PStarOptions {
  double max_deviation = 0.95;  ///< search p in [0, max]; p·w⁻ must stay < 1
  /// Bisection stops when the bracket [verified p, failing p] is this narrow (absolute in p).
  double tolerance = 1e-4;
  long max_boxes = 400'000;     ///< per rigorous test
  BoxShape shape;
  /// Called after each bisection step with (step, expected steps).
  std::function<void(int, int)> progress;
};

enum class PStarStatus {
  Bracketed,         ///< Θ(p_star) verified, Θ(p_fail) not (counterexample or undecided)
  BeyondMaximum,     ///< Θ(max_deviation) is verified: p* ≥ max_deviation
  FailsAtNominal,    ///< the condition fails already at p = 0 (e.g. β = 0)
};

struct PStarResult {
  PStarStatus status = PStarStatus::FailsAtNominal;
  std::string message;
  BoxCondition condition = BoxCondition::Dominance;
  double p_star = 0.0;  ///< the largest p at which the rigorous test proved the condition
  /// The smallest p at which it did not (the true p* lies in [p_star, p_fail] when p_fail was
  /// refuted by a counterexample; if it was only undecided, the true p* may exceed it).
  double p_fail = 0.0;
  bool p_fail_refuted = false;     ///< p_fail has a proven counterexample
  Eigen::VectorXd counterexample;  ///< λ at p_fail
  std::string failing;             ///< the failing condition at p_fail
  double tolerance = 0.0;
  int tests = 0;
  long boxes = 0;
};

/// Sweep over p.
struct EnvelopeOptions {
  double max_deviation = 0.6;
  int steps = 12;               ///< levels p_k = max·k/steps, k = 0..steps
  long samples = 100'000;       ///< uniform samples per level
  std::uint64_t seed = 1;       ///< sample i uses the stream of (seed, i) at every level
  int threads = 0;              ///< 0: every hardware thread
  bool corners = true;
  bool verified = true;         ///< verified worst ε / β_required per level
  bool beta = true;
  bool simulate = false;        ///< Monte Carlo simulation fraction per level
  int simulation_cases = 20;
  RunSettings run;              ///< integration and convergence criterion of those simulations
  BoxShape shape;
  PStarOptions p_star;          ///< for p* and p*_β (computed when verified)
  BoxAnalysisOptions box;       ///< per-level verified settings (optimized is ignored)
  /// (done, total) over levels and samples; called from the calling thread only.
  std::function<void(int, int)> progress;
};

struct EnvelopeLevel {
  double p = 0.0;
  std::optional<BoxWorstCase> minors_corners, epsilon_corners, beta_corners;
  std::optional<BoxWorstCase> epsilon_verified, beta_verified;
  bool minors_verified = false;     ///< proven positive over Θ(p) (Cauchy–Binet)
  double minors_verified_bound = 0.0;
  long samples = 0;
  double fraction_minors = 0.0;     ///< of the samples: all leading minors > 0
  double fraction_dominance = 0.0;  ///< minors and ε > 0
  double fraction_beta = 0.0;       ///< minors, ε > 0 and β_min > β_required
  double sampled_min_epsilon = 0.0; ///< over the samples (−∞ if a sample has no S·T)
  double sampled_max_beta = 0.0;    ///< over the samples (+∞ if some sample has ε ≤ 0)
  /// N_d time samples that can attain ζ for some sample of this level (the others are provably
  /// dominated and skipped; the sampled ζ values are unchanged).
  long time_samples_used = 0;
  int simulated = 0;                ///< Monte Carlo cases (0 when not simulated)
  int simulated_converged = 0;
  double fraction_converged = 0.0;
};

struct EnvelopeResult {
  std::vector<EnvelopeLevel> levels;
  std::optional<PStarResult> p_star;       ///< minors and ε
  std::optional<PStarResult> p_star_beta;  ///< with the configured β
  double preset_deviation = 0.0;           ///< max of the scenario's θ1 deviation
  double beta_given = 0.0;
  std::uint64_t seed = 0;
  int threads_used = 0;
  long disturbance_samples = 0;            ///< time samples of N_d behind β_required
  std::string sampling_message;
  std::string message;
};

/// The scenario-constant data (K, N_d samples), built once; all methods are const and
/// thread-safe (each call makes its own workspaces).
class EnvelopeAnalyzer {
 public:
  /// Throws InputError for a rank-deficient B̂ or sizes beyond the interval capacities.
  explicit EnvelopeAnalyzer(const Scenario& scenario, const DisturbanceSamplingOptions& sampling = {});

  /// Worst cases over one box by the requested methods.
  BoxAnalysis analyze(const ParameterBox& box, const BoxAnalysisOptions& options = {}) const;

  /// Rigorous decision: the condition holds on the whole box, or a proven counterexample.
  VerifyResult verify(const ParameterBox& box, BoxCondition condition, long max_boxes = 400'000) const;

  /// p* by bisection on p with verify().
  PStarResult p_star(BoxCondition condition, const PStarOptions& options = {}) const;

  /// The sweep.  Sampling uses options.threads threads; results do not depend on it.
  EnvelopeResult sweep(const EnvelopeOptions& options) const;

  const Scenario& scenario() const { return scenario_; }
  const Eigen::MatrixXd& K() const { return K_; }
  const DisturbanceSamples& samples() const { return samples_; }
  const FastZetaData& sorted_samples() const { return sorted_; }
  double beta_given() const { return beta_min_; }

 private:
  Scenario scenario_;
  Eigen::MatrixXd K_;
  DisturbanceSamples samples_;
  FastZetaData sorted_;
  double beta_min_ = 0.0;
  double lipschitz_Nd_ = 0.0, lipschitz_Nd_dot_ = 0.0;  // of ζ(M) in ‖M‖_F, see envelope.cpp
};

/// The rigorous test of minors and dominance for X(λ) = B·diag(λ)·K over lo ≤ λ ≤ hi (what
/// EnvelopeAnalyzer::verify does for BoxCondition::Dominance; it needs only B and K).
VerifyResult verify_dominance(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, const Eigen::VectorXd& lo,
                              const Eigen::VectorXd& hi, long max_boxes = 400'000);

/// p* for minors and dominance of X(λ) = B·diag(λ)·K (m = B.cols() arrays), by bisection with
/// verify_dominance.
PStarResult p_star_dominance(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, const PStarOptions& options = {});

/// One-line verdict texts.
const char* to_string(VerifyStatus status);
const char* to_string(PStarStatus status);
const char* to_string(BoxCondition condition);

}  // namespace sjacert
