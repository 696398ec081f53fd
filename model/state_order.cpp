#include "model/state_order.hpp"

#include <algorithm>
#include <cassert>

#include <fmt/format.h>

#include "model/allocation.hpp"
#include "model/input_error.hpp"

namespace sjacert {

namespace {

bool is_identity(const std::vector<int>& order) {
  for (std::size_t i = 0; i < order.size(); ++i)
    if (order[i] != static_cast<int>(i)) return false;
  return true;
}

Eigen::Index at(const std::vector<int>& order, Eigen::Index i) { return order[static_cast<std::size_t>(i)]; }

}  // namespace

bool is_permutation(const std::vector<int>& order, int n) {
  if (static_cast<int>(order.size()) != n) return false;
  std::vector<bool> seen(order.size(), false);
  for (const int k : order) {
    if (k < 0 || k >= n || seen[static_cast<std::size_t>(k)]) return false;
    seen[static_cast<std::size_t>(k)] = true;
  }
  return true;
}

Eigen::MatrixXd permutation_matrix(const std::vector<int>& order) {
  const int n = static_cast<int>(order.size());
  if (!is_permutation(order, n))
    throw InputError("ordering", fmt::format("'{}' is not a permutation of 0..{}", fmt::join(order, ","), n - 1));
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) P(i, order[static_cast<std::size_t>(i)]) = 1.0;
  return P;
}

std::vector<int> inverse_order(const std::vector<int>& order) {
  assert(is_permutation(order, static_cast<int>(order.size())));
  std::vector<int> inverse(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) inverse[static_cast<std::size_t>(order[i])] = static_cast<int>(i);
  return inverse;
}

Eigen::MatrixXd permute_rows(const Eigen::MatrixXd& M, const std::vector<int>& order) {
  assert(static_cast<Eigen::Index>(order.size()) == M.rows());
  Eigen::MatrixXd out(M.rows(), M.cols());
  for (Eigen::Index i = 0; i < M.rows(); ++i) out.row(i) = M.row(at(order, i));
  return out;
}

Eigen::MatrixXd permute_columns(const Eigen::MatrixXd& M, const std::vector<int>& order) {
  assert(static_cast<Eigen::Index>(order.size()) == M.cols());
  Eigen::MatrixXd out(M.rows(), M.cols());
  for (Eigen::Index j = 0; j < M.cols(); ++j) out.col(j) = M.col(at(order, j));
  return out;
}

Eigen::MatrixXd permute_symmetric(const Eigen::MatrixXd& M, const std::vector<int>& order) {
  return permute_columns(permute_rows(M, order), order);
}

Eigen::VectorXd permute_vector(const Eigen::VectorXd& v, const std::vector<int>& order) {
  assert(static_cast<Eigen::Index>(order.size()) == v.size());
  Eigen::VectorXd out(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) out(i) = v(at(order, i));
  return out;
}

Eigen::VectorXd unpermute_vector(const Eigen::VectorXd& v, const std::vector<int>& order) {
  assert(static_cast<Eigen::Index>(order.size()) == v.size());
  Eigen::VectorXd out(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) out(at(order, i)) = v(i);
  return out;
}

Scenario permute_scenario(const Scenario& s, const std::vector<int>& order) {
  if (static_cast<int>(order.size()) != s.n())
    throw InputError("ordering", fmt::format("expected {} entries (one per state)", s.n()));
  if (!is_permutation(order, s.n()))
    throw InputError("ordering", fmt::format("'{}' is not a permutation of 0..{}", fmt::join(order, ","), s.n() - 1));
  Scenario t = s;
  t.A = permute_symmetric(s.A, order);
  t.B = permute_rows(s.B, order);
  t.B_hat = permute_rows(s.B_hat, order);
  t.reference.A_m = permute_symmetric(s.reference.A_m, order);
  t.reference.B_m = permute_vector(s.reference.B_m, order);
  if (s.gust.direction.size() == s.n()) t.gust.direction = permute_vector(s.gust.direction, order);
  t.gains.k_s = permute_vector(s.gains.k_s, order);
  t.gains.beta = permute_vector(s.gains.beta, order);
  if (s.x0.size() == s.n()) t.x0 = permute_vector(s.x0, order);
  if (s.xm0.size() == s.n()) t.xm0 = permute_vector(s.xm0, order);
  if (s.controller.allocation) t.controller.allocation = permute_columns(*s.controller.allocation, order);
  if (s.controller.state_order) {
    // The same analysis order named in the new coordinates: old state k is new state inverse[k].
    assert(is_permutation(*s.controller.state_order, s.n()));
    const std::vector<int> inverse = inverse_order(order);
    for (int& k : *t.controller.state_order) k = inverse[static_cast<std::size_t>(k)];
  }
  t.name = s.name + fmt::format("[order {}]", fmt::join(order, ","));
  return t;
}

std::vector<int> analysis_order(const Scenario& s) {
  if (s.controller.state_order) return *s.controller.state_order;
  std::vector<int> order(static_cast<std::size_t>(std::max(s.n(), 0)));
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  return order;
}

bool has_state_order(const Scenario& s) { return s.controller.state_order && !is_identity(*s.controller.state_order); }

Eigen::MatrixXd ordered_B(const Scenario& s) {
  return has_state_order(s) ? permute_rows(s.B, *s.controller.state_order) : s.B;
}

Eigen::MatrixXd ordered_allocation(const Scenario& s) {
  Eigen::MatrixXd K = allocation_matrix(s);
  return has_state_order(s) ? permute_columns(K, *s.controller.state_order) : K;
}

Scenario in_state_order(const Scenario& s) {
  if (!has_state_order(s)) {
    Scenario t = s;
    t.controller.state_order.reset();
    return t;
  }
  const std::vector<int> order = *s.controller.state_order;
  Scenario base = s;
  base.controller.allocation = allocation_matrix(s);  // in the configured order
  base.controller.state_order.reset();
  Scenario t = permute_scenario(base, order);
  t.name = s.name;
  return t;
}

}  // namespace sjacert
