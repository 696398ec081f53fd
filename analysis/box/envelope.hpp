#pragma once
/// The uncertainty envelope (issue 4): the worst case of the certification quantities over a
/// box of actuator parameters, the largest certified deviation p*, and the sweep over p.
///
/// The pieces, one file each:
///   analysis/box/parameter_box.hpp      Θ(p) in λ = θ1*/θ̂1 coordinates
///   analysis/box/box_analysis.hpp       worst cases over a box by corners / optimized / verified
///   analysis/box/box_verification.hpp   the rigorous decision over a box (or a counterexample)
///   analysis/box/rigorous_bounders.hpp  the interval bounders behind "verified"
///   analysis/box/p_star.hpp             p* by bisection with the rigorous decision
///   analysis/box/envelope_sweep.hpp     the sweep over p (sampled fractions, worst cases, p*)
///
/// Quantities and conditions (every one over the whole box):
///   minors:     min_k det X_{1:k,1:k}(λ) > 0                  (Lemma 1 / Assumption 3)
///   dominance:  ε(λ) = min_i m_i(λ) > 0, (21)                  (requires the minors)
///   beta:       β_min > β_required(λ) = (ζ_Nd1 + ζ_Ṅd1/γ)/ε, (33); β_min = min_i β_ii, since
///               (33) must hold for every diagonal entry.

#include <Eigen/Dense>

#include "analysis/box/box_analysis.hpp"
#include "analysis/box/box_verification.hpp"
#include "analysis/certificate/disturbance_sampling.hpp"
#include "analysis/certificate/prepared_scenario.hpp"
#include "analysis/box/envelope_sweep.hpp"
#include "analysis/box/p_star.hpp"
#include "analysis/box/parameter_box.hpp"
#include "analysis/certificate/zeta.hpp"
#include "model/scenario.hpp"

namespace sjacert {

/// Throws InputError naming the scenario's source and plant.B when the rigorous (interval)
/// box analysis cannot take its size: at most kMaxIntervalStates states and
/// kMaxIntervalParameters arrays (solvers/interval_ldu.hpp).  Every command that proves
/// something over the box (certify, envelope, design, optimize, the review's box stage) checks
/// it before any work.
void require_box_analysis_size(const Scenario& scenario);

/// The scenario-constant data (K, N_d samples and their ζ blocks), built once; all methods are
/// const and thread-safe (each call makes its own workspaces).  Every certification quantity
/// is computed in the scenario's state order (controller.state_order, model/state_order.hpp);
/// the simulations of the sweep run the scenario as configured.
class EnvelopeAnalyzer {
 public:
  /// Analyses in_state_order(scenario).  Throws InputError for a rank-deficient B̂ or sizes
  /// beyond the interval capacities.
  explicit EnvelopeAnalyzer(const Scenario& scenario, const DisturbanceSamplingOptions& sampling = {});
  /// A view of a prepared scenario (analysis/certificate/prepared_scenario.hpp), sharing its
  /// samples with the other views of it.
  explicit EnvelopeAnalyzer(std::shared_ptr<const PreparedScenario> prepared);

  /// Worst cases over one box by the requested methods (analysis/box/box_analysis.cpp).
  BoxAnalysis analyze(const ParameterBox& box, const BoxAnalysisOptions& options = {}) const;

  /// Rigorous decision: the condition holds on the whole box, or a proven counterexample
  /// (analysis/box/box_verification.cpp); the hint and the warm start of dominance as in
  /// verify_dominance.
  VerifyResult verify(const ParameterBox& box, BoxCondition condition, long max_boxes = 400'000,
                      const Eigen::VectorXd* dominance_hint = nullptr, const OpenBoxes* dominance_warm = nullptr) const;

  /// p* by bisection on p with verify() (analysis/box/p_star.cpp).
  PStarResult p_star(BoxCondition condition, const PStarOptions& options = {}) const;

  /// The sweep (analysis/box/envelope_sweep.cpp).  Sampling uses options.threads threads; results
  /// do not depend on it.
  EnvelopeResult sweep(const EnvelopeOptions& options) const;

  /// The scenario as analysed: in its state order (in_state_order).
  const Scenario& scenario() const { return scenario_; }
  const Eigen::MatrixXd& K() const { return K_; }  ///< in the state order
  const DisturbanceSamples& samples() const { return samples_; }
  const ZetaBlocks& zeta_blocks() const { return zeta_blocks_; }
  double beta_given() const { return beta_min_; }

 private:
  std::shared_ptr<const PreparedScenario> prepared_;
  const Scenario& configured_;  ///< as given (simulated)
  const Scenario& scenario_;    ///< in its state order (analysed)
  const Eigen::MatrixXd& K_;
  const DisturbanceSamples& samples_;
  const ZetaBlocks& zeta_blocks_;
  double beta_min_ = 0.0;
};

}  // namespace sjacert
