#pragma once
/// Designs that enlarge the certified range p* (issue 4, beyond the paper).
///
/// Orderings.  The conditions of Lemma 1 and (21) are stated in one coordinate order, but the
/// same controller can be analysed in any of the n! orderings of the states: with the
/// permutation matrix P (new state i = old state order[i]) the closed loop in x' = P x has
/// A' = P A Pᵀ, B' = P B, K' = K Pᵀ, k_s' = P k_s, β' = P β (diagonal gains permuted alike), so
/// X' = P X Pᵀ and the controller is unchanged.  Each ordering that certifies Θ(p) certifies the
/// one controller, so the certified range is the best p* over the orderings.  (ζ of (24) is
/// invariant: S' = P S Pᵀ, N_d' = P N_d; only ε changes.)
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
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "analysis/envelope.hpp"
#include "analysis/monte_carlo.hpp"
#include "model/scenario.hpp"
#include "solvers/global_minimize.hpp"

namespace sjacert {

/// The permutation matrix with P(i, order[i]) = 1.  Throws InputError if `order` is not a
/// permutation of 0..n−1.
Eigen::MatrixXd permutation_matrix(const std::vector<int>& order);

/// The same closed loop written in the state order `order` (new state i = old order[i]):
/// A, B, B̂, the reference model, the gust vector, gains, initial states and an explicit
/// allocation are permuted as described in the file comment.
Scenario permute_scenario(const Scenario& scenario, const std::vector<int>& order);

/// An orthonormal basis of the null space of B̂ (m×(m−n)), from the SVD.
Eigen::MatrixXd null_space_basis(const Eigen::MatrixXd& B_hat);

struct OrderingResult {
  std::vector<int> order;
  PStarResult p_star;  ///< minors and dominance, rigorous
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
  AsGiven,     ///< the scenario as given (identity order, its K)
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
  std::vector<OrderingResult> orderings;  ///< all n! (empty when not requested)
  int best_ordering = -1;                 ///< index into orderings
  std::optional<AllocationResult> allocation;
  double nominal_p_star = 0.0;            ///< the scenario as given (identity order, its K)
  double best_p_star = 0.0;
  DesignKind best_kind = DesignKind::AsGiven;
  std::vector<int> best_order;
  Eigen::MatrixXd best_K;                 ///< the allocation of the best design (original order)
  std::optional<DesignValidation> validation;
};

/// Cheap, non-rigorous p*: bisection on p with the 2^m-vertex test of the minors and ε of
/// X(λ) = B·diag(λ)·K (exact for the minors; optimistic for ε when its worst case is not at a
/// vertex).  Used inside the allocation search only.
double vertex_p_star(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, double max_deviation, double tolerance);

DesignResult design(const Scenario& scenario, const DesignOptions& options = {});

}  // namespace sjacert
