#pragma once
/// Designs that enlarge the certified range p* (issue 4, beyond the paper).
///
/// Orderings.  The conditions of Lemma 1 and (21) are stated in one coordinate order, but the
/// same controller can be analysed in any of the n! orderings of the states
/// (model/state_order.hpp): with the permutation matrix P (new state i = old state order[i])
/// the closed loop in x' = P x has A' = P A Pᵀ, B' = P B, K' = K Pᵀ, k_s' = P k_s, β' = P β
/// (diagonal gains permuted alike), so X' = P X Pᵀ and the controller is unchanged.  Each
/// ordering that certifies Θ(p) certifies the one controller, so the certified range is the
/// best p* over the orderings.  The unpivoted factorization of P X Pᵀ is not the permuted
/// factorization of X, so S, T and ε change with the order (and with S, ζ of (24) and the β
/// bound); p* of minors and dominance depends on B' and K' only.  The order found is the
/// configuration key `controller.state_order`, which every certification then uses.
///
/// Allocation.  Any right inverse of B̂ keeps X = I at the nominal point when B = B̂:
/// K = B̂⁺ + N Z with N an orthonormal basis of the null space of B̂ (m×(m−n)) and Z free
/// ((m−n)×n).  Z is searched with NLopt (solvers/global_minimize) to maximise a cheap,
/// non-rigorous p* (bisection on p with the vertex test: exact for the minors, an estimate for
/// ε); the final design's p* is then verified rigorously.  A new K changes the controller, so
/// the best design is validated by Monte Carlo simulation at its p*.

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "analysis/box/envelope.hpp"
#include "analysis/simulation/monte_carlo.hpp"
#include "model/configuration.hpp"
#include "model/scenario.hpp"
#include "model/state_order.hpp"
#include "solvers/global_minimize.hpp"

namespace sjacert {

/// An orthonormal basis of the null space of B̂ (m×(m−n)), from the SVD.
Eigen::MatrixXd null_space_basis(const Eigen::MatrixXd& B_hat);

struct OrderingResult {
  std::vector<int> order;
  /// Whether p_star was computed.  An ordering is skipped when its p_star_bound is at most the
  /// best proven p* (it cannot win), or when the budget of proofs ran out.
  bool proven = false;
  PStarResult p_star;  ///< minors and dominance, rigorous (when proven)
  /// A proven upper bound: p* < p_star_bound, from a vertex of Θ(p_star_bound) where a leading
  /// minor or ε is ≤ 0 in interval arithmetic (the vertex test's bisection); +∞ when none.
  double p_star_bound = std::numeric_limits<double>::infinity();
};

struct AllocationResult {
  Eigen::MatrixXd K;            ///< the best allocation (m×n, original state order)
  Eigen::MatrixXd Z;            ///< its null-space coordinates (in the analysed ordering)
  std::vector<int> order;       ///< the ordering in which it was optimised and verified
  double p_star_estimate = 0.0; ///< the cheap (vertex) p* the search maximised — not a proof
  PStarResult p_star;           ///< rigorous p* of the final K
  double nominal_p_star = 0.0;  ///< rigorous p* of K = B̂⁺ in the same ordering
  GlobalMinimizeResult search;  ///< the NLopt run
};

struct DesignValidation {
  double deviation = 0.0;   ///< the p* simulated
  int cases = 0;
  int converged = 0;
  int diverged = 0;
  std::uint64_t seed = 0;
  double worst_tail_error = 0.0;
  std::string message;
};

struct DesignOptions {
  bool orderings = true;
  bool allocation = true;
  PStarOptions p_star;  ///< for every rigorous p*
  /// Z entries are searched in [−z_bound, z_bound] × max|B̂⁺|.
  double z_bound = 2.0;
  GlobalMinimizeOptions optimizer = default_optimizer();
  /// Tolerance of the cheap p* inside the search (absolute in p).
  double search_tolerance = 1e-3;
  bool validate = true;       ///< Monte Carlo of the best design at its p*
  int validation_cases = 20;
  RunSettings run;            ///< integration and convergence criterion of the validation
  std::uint64_t seed = 1;
  int threads = 0;            ///< orderings and Monte Carlo; 0: every hardware thread
  /// Budget of rigorous p* computations for the orderings (each an interval branch and bound
  /// bisection).  The orderings are proven in decreasing order of their vertex bound until no
  /// bound left exceeds the best proven p*, which usually takes a few of the n! (n = 6: 720).
  int max_ordering_proofs = 120;
  std::function<void(int, int)> progress;  ///< (step, steps), from the calling thread

  static GlobalMinimizeOptions default_optimizer() {
    GlobalMinimizeOptions o;
    o.global_max_evaluations = 600;
    o.local_max_evaluations = 300;
    return o;
  }
};

enum class DesignStatus { Improved, NoImprovement, NotCertifiable };
inline constexpr std::array<std::pair<DesignStatus, std::string_view>, 3> kDesignStatusNames{
    {{DesignStatus::Improved, "improved"},
     {DesignStatus::NoImprovement, "no_improvement"},
     {DesignStatus::NotCertifiable, "not_certifiable"}}};
constexpr const auto& enum_names(DesignStatus) { return kDesignStatusNames; }

/// Which design is best.
enum class DesignKind {
  AsGiven,     ///< the scenario as given (its state order, its K)
  Ordering,    ///< another state ordering of the same controller
  Allocation,  ///< an optimized allocation K
};
inline constexpr std::array<std::pair<DesignKind, std::string_view>, 3> kDesignKindNames{
    {{DesignKind::AsGiven, "as_given"}, {DesignKind::Ordering, "ordering"}, {DesignKind::Allocation, "allocation"}}};
constexpr const auto& enum_names(DesignKind) { return kDesignKindNames; }
/// In words: "as given", "ordering", "allocation".
std::string_view describe(DesignKind kind);

struct DesignResult {
  DesignStatus status = DesignStatus::NoImprovement;
  std::string message;
  std::vector<OrderingResult> orderings;  ///< all n! (empty when not requested), lexicographic
  int best_ordering = -1;                 ///< index into orderings
  int orderings_proven = 0;               ///< how many have a rigorous p*
  int orderings_budget = 0;               ///< DesignOptions::max_ordering_proofs
  /// The budget (max_ordering_proofs) ran out while some unproven ordering's bound still
  /// exceeded the best proven p*: the best ordering is the best proven one, not necessarily the
  /// best of all.
  bool orderings_budget_exhausted = false;
  std::string orderings_message;          ///< how the orderings were searched and what it cost
  std::optional<AllocationResult> allocation;
  double nominal_p_star = 0.0;            ///< the scenario as given (its state order, its K)
  double best_p_star = 0.0;
  DesignKind best_kind = DesignKind::AsGiven;
  std::vector<int> best_order;            ///< in the configured coordinates (controller.state_order)
  Eigen::MatrixXd best_K;                 ///< the allocation of the best design (original order)
  std::optional<DesignValidation> validation;
};

/// Cheap, non-rigorous p*: bisection on p with the 2^m-vertex test of the minors and ε of
/// X(λ) = B·diag(λ)·K (exact for the minors; optimistic for ε when its worst case is not at a
/// vertex).  Beyond 12 arrays the test is at the vertex a descent over the vertices ends on
/// (about 5m point values per test; more optimistic still).  Used inside the allocation search
/// and the optimizer's estimate only; every reported p* is proven separately.
double vertex_p_star(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, double max_deviation, double tolerance);

/// The bisection of the vertex test on Θ(p) of `shape` (the vertices of lambda_bounds), and a
/// proven upper bound of the rigorous p*: the smallest deviation tested at which a failing
/// vertex is also refuted in interval arithmetic (a leading minor or ε ≤ 0 proven there), so
/// that no proof can reach it; +∞ when no failing vertex was refuted.  Floating-point vertex
/// values, 2^m per test; beyond 12 arrays the vertex a descent ends on (about 5m values), whose
/// refutation bounds p* as well.
double vertex_p_star_bound(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, const PStarOptions& options);

/// The scenario as given is analysed in its `controller.state_order` (the identity when it
/// sets none); the orderings are all n! orders of its states, and best_order names the states
/// as the configuration does, so that it is the `controller.state_order` of the best design.
DesignResult design(const Scenario& scenario, const DesignOptions& options = {});

/// The best design as a complete configuration: `configuration` with
/// `controller.state_order` = best_order and `controller.allocation` = best_K (both always
/// written, so that the file does not depend on a default), each with a comment that says
/// where it comes from.  certify on it reproduces best_p_star bit for bit: the permuted B and
/// K it analyses are the numbers design analysed (a permutation only moves entries).
Configuration design_configuration(const Configuration& configuration, const DesignResult& result);

}  // namespace sjacert
