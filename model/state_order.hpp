#pragma once
/// The state ordering of the certificate, `controller.state_order`.
///
/// Lemma 1 (the S·T factorization (20)) and the dominance margins (21) are stated in one
/// coordinate order of the states, and the same closed loop can be written in any of the n!
/// orders.  With the permutation matrix P, P(i, order[i]) = 1 (new state i = old state
/// order[i]), the loop in x' = P x has
///     A' = P A Pᵀ, B' = P B, B̂' = P B̂, A_m' = P A_m Pᵀ, B_m' = P B_m, g' = P g,
///     k_s' = P k_s, β' = P β (diagonal gains permuted alike), x0' = P x0, x_m0' = P x_m0,
///     K' = K Pᵀ,
/// so X' = Ω'K' = P X Pᵀ and u_d = K'(μ0' − μ1') = K(μ0 − μ1): the controller and every
/// trajectory are unchanged.  What changes is the analysis: the unpivoted LDU of P X Pᵀ is not
/// the permuted LDU of X, so S, T, ε, Q, ζ of (24), β_required (33) and the k_s tests (46)
/// all depend on the order.  Each order that certifies certifies the one controller
/// (analysis/box/design.hpp searches them).
///
/// Every certification (the point certificate, the box analysis and p*, the envelope, the
/// attraction region, the certificate constraints of the gain optimization) analyses a
/// scenario in its state order, through in_state_order(); simulation ignores it.  Permuting
/// copies entries and never multiplies, so it is exact.

#include <optional>
#include <vector>

#include <Eigen/Dense>

#include "model/scenario.hpp"

namespace sjacert {

/// True when `order` is a permutation of 0..n−1.
bool is_permutation(const std::vector<int>& order, int n);

/// The permutation matrix with P(i, order[i]) = 1.  Throws InputError if `order` is not a
/// permutation of 0..n−1.
Eigen::MatrixXd permutation_matrix(const std::vector<int>& order);

/// The inverse permutation: inverse[order[i]] = i (Pᵀ).
std::vector<int> inverse_order(const std::vector<int>& order);

/// P M: row i of the result is row order[i] of M.
Eigen::MatrixXd permute_rows(const Eigen::MatrixXd& M, const std::vector<int>& order);
/// M Pᵀ: column i of the result is column order[i] of M.
Eigen::MatrixXd permute_columns(const Eigen::MatrixXd& M, const std::vector<int>& order);
/// P M Pᵀ.
Eigen::MatrixXd permute_symmetric(const Eigen::MatrixXd& M, const std::vector<int>& order);
/// P v: entry i of the result is v(order[i]).
Eigen::VectorXd permute_vector(const Eigen::VectorXd& v, const std::vector<int>& order);
/// Pᵀ v: back from the permuted coordinates (entry order[i] of the result is v(i)).
Eigen::VectorXd unpermute_vector(const Eigen::VectorXd& v, const std::vector<int>& order);

/// The same closed loop written in the state order `order` (see the file comment): A, B, B̂,
/// the reference model, the gust vector, gains, initial states and an explicit allocation are
/// permuted; a `controller.state_order` is carried over so that it names the same analysis
/// order in the new coordinates.  Throws InputError if `order` is not a permutation of the
/// n states.
Scenario permute_scenario(const Scenario& scenario, const std::vector<int>& order);

/// The order in which the scenario is certified: `controller.state_order`, or the identity.
std::vector<int> analysis_order(const Scenario& scenario);
/// True when the scenario sets a state order other than the identity.
bool has_state_order(const Scenario& scenario);

/// B and K as the certificate of the scenario analyses them, without copying the rest:
/// in_state_order(scenario).B and allocation_matrix(in_state_order(scenario)).
Eigen::MatrixXd ordered_B(const Scenario& scenario);
Eigen::MatrixXd ordered_allocation(const Scenario& scenario);

/// The scenario as its certificate analyses it: permuted to its `controller.state_order`,
/// with the allocation made explicit as K' = K Pᵀ where K = allocation_matrix(scenario) is
/// the allocation in the configured order (so a pseudoinverse is not recomputed in the new
/// order), and without a state order (the result is in the identity order of itself, so
/// in_state_order is idempotent).  Without a state order, or with the identity, the scenario
/// is returned unchanged (but for the cleared key).  The name and the source are kept.
/// Throws InputError for a rank-deficient B̂ without an explicit allocation.
Scenario in_state_order(const Scenario& scenario);

}  // namespace sjacert
