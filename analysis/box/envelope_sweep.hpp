#pragma once
/// The sweep over the deviation p (EnvelopeAnalyzer::sweep, analysis/box/envelope.hpp): at levels
/// p_k = max·k/steps, the sampled fractions of Θ(p_k) that satisfy each condition, the corners
/// and verified worst cases (analysis/box/box_analysis.hpp), optionally Monte Carlo simulation, and
/// p*, p*_β (analysis/box/p_star.hpp).

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "analysis/box/box_analysis.hpp"
#include "analysis/box/p_star.hpp"
#include "analysis/box/parameter_box.hpp"
#include "analysis/simulation/physical_limits.hpp"
#include "model/run_settings.hpp"

namespace sjacert {

/// Samples per random stream of the sweep: block c of every level (samples c·B .. c·B + B − 1)
/// draws from RandomStream(seed, c) (solvers/random_stream.hpp), λ_j of a sample in order; a
/// stream costs ~15 µs to construct, one per sample would dominate the ~1 µs of a sample.
inline constexpr long kEnvelopeSampleBlock = 4096;

struct EnvelopeOptions {
  double max_deviation = 0.6;
  int steps = 12;               ///< levels p_k = max·k/steps, k = 0..steps
  long samples = 100'000;       ///< uniform samples per level
  std::uint64_t seed = 1;       ///< block c of kEnvelopeSampleBlock samples uses stream (seed, c)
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

  /// Throws InputError naming the field: steps >= 1, samples >= 0, max_deviation >= 0 (finite),
  /// threads >= 0, simulation_cases >= 1 with simulate, and p_star's (PStarOptions::validate).
  void validate() const;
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
  /// The simulations' peaks against the physical limits (analysis/simulation/physical_limits.hpp):
  /// the check of the level's cases (status NotSet when the scenario sets no limit).
  LimitsCheck limits;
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

}  // namespace sjacert
