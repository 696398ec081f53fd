#include "model/allocation.hpp"

#include <limits>

#include "model/input_error.hpp"

namespace sjacert {

int numerical_rank(const Eigen::MatrixXd& matrix) {
  if (matrix.size() == 0) return 0;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(matrix);
  const auto& s = svd.singularValues();
  const double tol = static_cast<double>(std::max(matrix.rows(), matrix.cols())) *
                     std::numeric_limits<double>::epsilon() * s(0);
  int rank = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i)
    if (s(i) > tol) ++rank;
  return rank;
}

Eigen::MatrixXd allocation_matrix(const Scenario& scenario) {
  if (scenario.controller.allocation) return *scenario.controller.allocation;
  const Eigen::MatrixXd& B_hat = scenario.B_hat;
  if (numerical_rank(B_hat) < B_hat.rows())
    throw InputError(scenario.source + ": plant.B_hat",
                     "rank-deficient (rank < n); the pseudoinverse allocation cannot invert it");
  return B_hat.completeOrthogonalDecomposition().pseudoInverse();
}

}  // namespace sjacert
