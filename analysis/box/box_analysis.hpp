#pragma once
/// The worst case of the certification quantities over one parameter box by three methods,
/// each with its guarantee label (EnvelopeAnalyzer::analyze, analysis/box/envelope.hpp):
///   "corners"   — the 2^m vertices (floating point).  Exact for the minors (each leading minor
///                 of B·diag(λ)·K is multilinear in λ by Cauchy–Binet, so its minimum over a box
///                 is at a vertex); for ε and β_required (rational in λ) only a vertex estimate.
///   "optimized" — NLopt global search (DIRECT-L) then a local polish (solvers/global_minimize);
///                 an attained value, no proof of global optimality.
///   "verified"  — branch and bound with interval arithmetic (analysis/box/rigorous_bounders): a
///                 bound proven for every λ in the box (for the minors: the Cauchy–Binet vertex
///                 minimum evaluated in interval arithmetic).  For β_required the bound is
///                 rigorous over the parameter box and in time (ζ⁺ of analysis/certificate/zeta.hpp: the
///                 samples plus a proven interpolation bound and the Lyapunov tail).

#include <array>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "analysis/box/box_verification.hpp"
#include "analysis/box/parameter_box.hpp"
#include "solvers/global_minimize.hpp"

namespace sjacert {

enum class BoxMethod { Corners, Optimized, Verified };
inline constexpr std::array<std::pair<BoxMethod, std::string_view>, 3> kBoxMethodNames{
    {{BoxMethod::Corners, "corners"}, {BoxMethod::Optimized, "optimized"}, {BoxMethod::Verified, "verified"}}};
constexpr const auto& enum_names(BoxMethod) { return kBoxMethodNames; }

/// KsMargin: λ0 − ρ2²/(4λ_min(k_s)) of (46) at the configured k_s (> 0 passes); WMinEig:
/// λ_min(W) (> 0 passes).
enum class BoxQuantity { MinLeadingMinor, Epsilon, BetaRequired, KsMargin, WMinEig };
inline constexpr std::array<std::pair<BoxQuantity, std::string_view>, 5> kBoxQuantityNames{
    {{BoxQuantity::MinLeadingMinor, "min_leading_minor"},
     {BoxQuantity::Epsilon, "epsilon"},
     {BoxQuantity::BetaRequired, "beta_required"},
     {BoxQuantity::KsMargin, "ks_margin"},
     {BoxQuantity::WMinEig, "w_min_eig"}}};
constexpr const auto& enum_names(BoxQuantity) { return kBoxQuantityNames; }

/// The condition a quantity decides: minors, dominance, beta, ks, w.
BoxCheck condition_of(BoxQuantity quantity);
/// Its identifier ("minors", "dominance", "beta", "ks", "w").
std::string_view condition_name(BoxQuantity quantity);

/// The worst case of one quantity over a box by one method.
struct BoxWorstCase {
  BoxQuantity quantity = BoxQuantity::Epsilon;
  BoxMethod method = BoxMethod::Corners;
  /// corners / optimized: the worst value found (attained at `at`).
  /// verified: the proven bound — a lower bound for the minors, ε and the two Lyapunov margins,
  /// an upper bound for β_required (−∞ / +∞ when a counterexample makes the quantity undefined
  /// there).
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
  bool ks = true;    ///< also the (46) margin and λ_min(W) at the configured k_s
  GlobalMinimizeOptions optimizer;
  /// Verified minimisation stops when the bracket [proven bound, attained value] is this
  /// narrow (absolute, for ε; the margins are O(1) quantities, ε = 1 at X = I).
  double epsilon_tolerance = 1e-6;
  /// Relative bracket width for the verified β_required maximum.
  double beta_relative_tolerance = 1e-4;
  /// Box budget of one verified branch and bound (deterministic; no time limit).  A decision
  /// (is the condition proven, or refuted?) gets all of it; the refinement of a bracket, which
  /// only narrows the reported worst value, gets max_boxes / kBracketBudgetShare, and a bracket
  /// whose refinement ran out says so in its message.
  long max_boxes = 400'000;

  /// Throws InputError naming the field: epsilon_tolerance > 0, beta_relative_tolerance > 0
  /// (both finite), max_boxes >= 1.
  void validate() const;
};

/// The share of BoxAnalysisOptions::max_boxes a bracket's refinement may use.
inline constexpr long kBracketBudgetShare = 8;

struct BoxAnalysis {
  ParameterBox box;
  std::vector<BoxWorstCase> minors;   ///< one entry per method run, in the order C, O, V
  std::vector<BoxWorstCase> epsilon;
  std::vector<BoxWorstCase> beta;     ///< empty when !options.beta
  std::vector<BoxWorstCase> ks;       ///< (46) margin; empty when !options.ks
  std::vector<BoxWorstCase> W;        ///< λ_min(W); empty when !options.ks
  double beta_given = 0.0;            ///< β_min = min_i β_ii
  bool verified_minors = false;       ///< proven over the whole box
  bool verified_dominance = false;
  bool verified_beta = false;
  bool verified_ks = false;           ///< (46) proven over the whole box (with minors and ε)
  bool verified_W = false;            ///< W ≻ 0 proven over the whole box (with minors and ε)
  /// Every condition of Theorem 1 proven over the whole box — minors, dominance, (33), (46) —
  /// and the controller's sign the one the proof assumes.  False whenever one was not analysed.
  bool certified = false;
  bool certified_with_W = false;      ///< the same with W ≻ 0 in place of (46)
  bool controller_sign_ok = true;     ///< controller.mu1_sign = "convergent"
  std::string message;
  /// Why the corners method was not run although asked for (2^m vertices are too many), or empty.
  std::string corners_skipped;
};

}  // namespace sjacert
