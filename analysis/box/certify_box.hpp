#pragma once
/// `sjacert certify`'s library entry point: the box verdict of every condition by three methods
/// (corners, optimized, verified) and the certified ranges p*, p*_β and p*_cert.  The command,
/// the Python binding and the review's box stage all call it, so the stage is assembled once.

#include <functional>
#include <optional>
#include <string>

#include "analysis/box/envelope.hpp"
#include "model/scenario.hpp"

namespace sjacert {

struct BoxCertification {
  BoxAnalysis analysis;     ///< every condition over the box, three methods
  PStarResult p_star;       ///< minors and dominance
  PStarResult p_star_beta;  ///< with the configured β
  /// every condition of Theorem 1 ((20), (21), (33), (46) at the configured k_s)
  PStarResult p_star_certificate;
  long disturbance_samples = 0;
  /// Where the box came from: "--deviation 0.2", an identification ("identify --bench …: 95 %
  /// confidence intervals"), or the configuration's [uncertainty] section.
  std::string box_source;
};

struct BoxCertificationOptions {
  /// The box Θ(p) of this deviation; absent: the scenario's own box ([uncertainty]).
  std::optional<double> deviation;
  /// Tolerance, box budget and shape of the three p* bisections; the box budget of `analysis`
  /// too.
  PStarOptions p_star;
  BoxAnalysisOptions analysis;
  /// (done, total) over the three p* bisections, from the calling thread.
  std::function<void(int, int)> progress;

  /// Throws InputError naming the field: a deviation outside [0, 1), a tolerance outside
  /// [1e-12, 0.5], a box budget below 1.
  void validate() const;
};

/// The analysis and the three p* over the configured box (or Θ(deviation)).  The analyzer's
/// scenario is the one analysed; pass a shared analyzer to reuse its ζ samples (the review's
/// envelope stage does).
BoxCertification certify(const EnvelopeAnalyzer& analyzer, const BoxCertificationOptions& options);

}  // namespace sjacert
