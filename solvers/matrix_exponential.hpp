#pragma once
/// x ↦ e^{A s} x for one fixed square matrix A and many (s, x): the propagator of the linear
/// system ẋ = A x.
///
/// Method.  When A has a well-conditioned eigenvector matrix V (A = V Λ V⁻¹), e^{A s} x =
/// V e^{Λ s} V⁻¹ x costs two complex matrix–vector products per call.  Diagonalization loses
/// about log10 cond(V) digits, so when cond(V) exceeds `max_eigenvector_condition` (A defective
/// or nearly so, e.g. a Jordan block) each call forms e^{A s} by Padé scaling and squaring
/// (Eigen's MatrixFunctions) instead.

#include <array>
#include <string_view>
#include <utility>

#include <Eigen/Dense>

namespace sjacert {

enum class ExponentialMethod {
  Eigendecomposition,   ///< V e^{Λ s} V⁻¹ x (cond V within the limit)
  PadeScalingSquaring,  ///< e^{A s} formed at each call (defective or ill-conditioned V)
};
inline constexpr std::array<std::pair<ExponentialMethod, std::string_view>, 2> kExponentialMethodNames{
    {{ExponentialMethod::Eigendecomposition, "eigendecomposition"},
     {ExponentialMethod::PadeScalingSquaring, "pade_scaling_squaring"}}};
constexpr const auto& enum_names(ExponentialMethod) { return kExponentialMethodNames; }

struct MatrixExponentialOptions {
  /// Largest cond₂(V) (ratio of the extreme singular values of the eigenvector matrix) for
  /// which the eigendecomposition is used: it loses about log10 of it in digits, 6 of 16 here.
  double max_eigenvector_condition = 1e6;

  /// Throws std::invalid_argument naming the first field out of its range.
  void validate() const;
};

class MatrixExponential {
 public:
  /// Analyses A once (eigendecomposition and the conditioning of V).  A must be square.
  explicit MatrixExponential(const Eigen::MatrixXd& A, const MatrixExponentialOptions& options = {});

  /// e^{A s} x.
  Eigen::VectorXd apply(double s, const Eigen::VectorXd& x) const;

  ExponentialMethod method() const {
    return diagonal_ ? ExponentialMethod::Eigendecomposition : ExponentialMethod::PadeScalingSquaring;
  }

 private:
  Eigen::MatrixXd A_;
  Eigen::MatrixXcd V_, V_inv_;
  Eigen::VectorXcd lambda_;
  bool diagonal_ = false;
};

}  // namespace sjacert
