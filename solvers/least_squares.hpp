#pragma once
/// Nonlinear least squares with Ceres behind types of our own: parameter blocks (bounds, held
/// or free), residual blocks with a robust loss, a summary, the covariance and the
/// identifiability of the parameters.  Only solvers/ sees Ceres.
///
///     minimize  ½ Σ_b ρ_b(‖f_b(p)‖²)   over the free parameter blocks, within their bounds
///
/// After the solve the result carries
///   * the summary: termination (an enum), iterations, initial and final cost, Ceres's message;
///   * per residual block the residual f_b and the loss derivatives ρ'(s), ρ''(s) at
///     s = ‖f_b‖² (the weights of a robust fit);
///   * the identifiability: the rank of the Jacobian J at the solution and its null space,
///     from the SVD of J with unit column norms (Jacobi scaling, so that the rank does not
///     depend on the parameters' units).  A singular value σ_k is zero when
///     σ_k/σ_max < sqrt(min_reciprocal_condition) (the criterion of ceres::Covariance on the
///     eigenvalues σ² of JᵀJ);
///   * the covariance (JᵀJ)⁺ (not multiplied by any residual variance: that is the caller's
///     statistics), from ceres::Covariance with the DENSE_SVD algorithm and the null space
///     found above dropped, so rank deficiency is reported, not fatal.
/// Mathematical outcomes (no convergence, rank deficiency, an initial value that is not finite
/// or outside its bounds) are statuses; a malformed problem (sizes that do not match) is a
/// broken invariant (assert).
///
/// Nothing is printed: Ceres runs with logging_type = SILENT, and the first solve sets glog's
/// threshold so that no Ceres warning reaches stderr (before InitGoogleLogging glog writes
/// every message there; only FATAL ones, a failed CHECK, are kept).  Ceres's own messages are
/// rewritten to one line without memory addresses (a parameter block is named) and without
/// "nan" spellings of the C library ("NaN"), so that they can go into reports unchanged.

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

namespace sjacert {

/// Robust loss ρ(s) of a residual block, s = ‖f‖², scale a (in the residual's units),
/// as Ceres defines them: none ρ = s; Huber ρ = s for s ≤ a², 2a√s − a² beyond;
/// Cauchy ρ = a² log(1 + s/a²).
enum class RobustLoss { None, Huber, Cauchy };
inline constexpr std::array<std::pair<RobustLoss, std::string_view>, 3> kRobustLossNames{
    {{RobustLoss::None, "none"}, {RobustLoss::Huber, "huber"}, {RobustLoss::Cauchy, "cauchy"}}};
constexpr const auto& enum_names(RobustLoss) { return kRobustLossNames; }

/// ρ(s), ρ'(s), ρ''(s) of a loss (the same formulas Ceres applies).
std::array<double, 3> robust_loss_derivatives(RobustLoss loss, double scale, double s);

/// A residual block's function, f(p_1, ..., p_k): our interface, implemented by automatic
/// differentiation in solvers/identification/identification_residuals.hpp.  `jacobians` is null or holds one
/// row-major residual_count × size array per parameter block (an entry may be null).
class ResidualFunction {
 public:
  virtual ~ResidualFunction() = default;
  virtual int residual_count() const = 0;
  virtual const std::vector<int>& parameter_block_sizes() const = 0;
  /// false when f cannot be evaluated at this point (the solver then shortens its step).
  virtual bool evaluate(const double* const* parameters, double* residuals, double** jacobians) const = 0;
};

/// Whether a parameter block is estimated or held at its value.
enum class ParameterFreedom { Free, Held };
inline constexpr std::array<std::pair<ParameterFreedom, std::string_view>, 2> kParameterFreedomNames{
    {{ParameterFreedom::Free, "free"}, {ParameterFreedom::Held, "held"}}};
constexpr const auto& enum_names(ParameterFreedom) { return kParameterFreedomNames; }

struct ParameterBlock {
  std::string name;            ///< for messages, e.g. "theta1"
  std::vector<double> values;  ///< initial values
  std::vector<double> lower;   ///< empty: unbounded below; else one bound per value (−inf allowed)
  std::vector<double> upper;   ///< empty: unbounded above; else one bound per value (+inf allowed)
  ParameterFreedom freedom = ParameterFreedom::Free;
};

struct ResidualBlock {
  std::shared_ptr<const ResidualFunction> function;
  std::vector<int> parameter_blocks;  ///< indices into LeastSquaresProblem::parameters
  RobustLoss loss = RobustLoss::None;
  double loss_scale = 1.0;            ///< a, in the residual's units (ignored for None)
};

struct LeastSquaresProblem {
  std::vector<ParameterBlock> parameters;
  std::vector<ResidualBlock> residuals;
};

/// Which Jacobian the covariance is computed from: J itself (the caller applies its own
/// robust-statistics correction), or J with Ceres's loss correction (√ρ' J where ρ'' ≤ 0).
enum class CovarianceJacobian { Plain, Robustified };
inline constexpr std::array<std::pair<CovarianceJacobian, std::string_view>, 2> kCovarianceJacobianNames{
    {{CovarianceJacobian::Plain, "plain"}, {CovarianceJacobian::Robustified, "robustified"}}};
constexpr const auto& enum_names(CovarianceJacobian) { return kCovarianceJacobianNames; }

struct LeastSquaresOptions {
  int max_iterations = 200;
  /// Stop when the relative cost decrease of a step is below this.  Near the minimum the
  /// excess cost is quadratic in the error of the estimate, so a tolerance τ leaves an error of
  /// about √τ of the estimate's own spread: Ceres's default (1e-6) stops at 1e-3 of it; 1e-15,
  /// just above the rounding of the cost, goes as far as the cost can resolve (about √ε).
  double function_tolerance = 1e-15;
  /// Stop when max |gradient| (projected on the bounds) is below this.
  double gradient_tolerance = 1e-14;
  /// Stop when a step is below this relative to the parameters (‖Δp‖ ≤ tol·(‖p‖ + tol)).
  double parameter_tolerance = 1e-13;
  /// Rank criterion on the eigenvalues of the column-scaled JᵀJ: λ/λ_max below this is zero
  /// (1e-14, ceres::Covariance's default: singular values below 1e-7 of the largest, about
  /// what double rounding of a Jacobian evaluated to 1e-16 leaves distinguishable).
  double min_reciprocal_condition = 1e-14;
  /// A coordinate is identifiable when its unit vector (column-scaled) has a component below
  /// this in the null space.  Null vectors from the SVD are accurate to about
  /// ε/sqrt(min_reciprocal_condition) ≈ 2e-9, so 1e-6 leaves a margin of 450.
  double null_space_tolerance = 1e-6;
  CovarianceJacobian covariance_jacobian = CovarianceJacobian::Plain;
  int threads = 1;

  /// Why these options are invalid (naming the field, its value and the constraint), or
  /// nothing when they are valid.
  std::optional<std::string> invalid_reason() const;
};

enum class LeastSquaresTermination { Converged, IterationLimit, Failure };
inline constexpr std::array<std::pair<LeastSquaresTermination, std::string_view>, 3>
    kLeastSquaresTerminationNames{{{LeastSquaresTermination::Converged, "converged"},
                                   {LeastSquaresTermination::IterationLimit, "iteration_limit"},
                                   {LeastSquaresTermination::Failure, "failure"}}};
constexpr const auto& enum_names(LeastSquaresTermination) { return kLeastSquaresTerminationNames; }

struct LeastSquaresSummary {
  LeastSquaresTermination termination = LeastSquaresTermination::Failure;
  int iterations = 0;         ///< successful + unsuccessful steps
  double initial_cost = 0.0;  ///< ½ Σ ρ(‖f‖²) at the initial values
  double final_cost = 0.0;
  std::string message;        ///< Ceres's one-line reason
};

enum class CovarianceStatus { FullRank, RankDeficient, Failed };
inline constexpr std::array<std::pair<CovarianceStatus, std::string_view>, 3> kCovarianceStatusNames{
    {{CovarianceStatus::FullRank, "full_rank"},
     {CovarianceStatus::RankDeficient, "rank_deficient"},
     {CovarianceStatus::Failed, "failed"}}};
constexpr const auto& enum_names(CovarianceStatus) { return kCovarianceStatusNames; }

/// Rank and null space of the Jacobian at the solution (free coordinates only).
struct Identifiability {
  int free_coordinates = 0;
  int rank = 0;
  /// Singular values of the column-scaled Jacobian, descending, divided by the largest.
  Eigen::VectorXd singular_values;
  /// Directions δp (all coordinates, block after block; zero on held blocks) along which the
  /// fit does not change to first order: one unit column per missing rank.
  Eigen::MatrixXd null_space;
  /// Per coordinate: the length of the projection of its (column-scaled) unit vector onto the
  /// null space; 0 for a fully identifiable coordinate, 1 for one the data do not see at all,
  /// 0 for held coordinates.
  Eigen::VectorXd null_share;
  double tolerance = 0.0;  ///< options.null_space_tolerance
  bool identifiable(Eigen::Index coordinate) const { return null_share(coordinate) < tolerance; }
};

struct LeastSquaresResult {
  std::vector<std::vector<double>> values;  ///< the solution, per parameter block
  std::vector<int> offsets;                 ///< first coordinate of each block
  LeastSquaresSummary summary;
  std::vector<Eigen::VectorXd> residuals;   ///< f_b at the solution, per residual block (no loss)
  Eigen::VectorXd rho1, rho2;               ///< ρ'(s), ρ''(s) per residual block (1 and 0 for None)
  /// Coordinates at one of their bounds at the solution (the covariance there is local only).
  std::vector<int> at_bound;
  CovarianceStatus covariance_status = CovarianceStatus::Failed;
  std::string covariance_message;
  /// (JᵀJ)⁺ over all coordinates (zero rows and columns for held blocks).
  Eigen::MatrixXd covariance;
  /// J at the solution, as the covariance uses it (covariance_jacobian): one row per scalar
  /// residual, residual blocks in order;
  /// one column per coordinate (zero for held blocks).  Empty when J could not be evaluated.
  /// With the covariance it gives the estimate's linear response to a change δf of the data,
  /// δp = −(JᵀJ)⁺Jᵀ δf.
  Eigen::MatrixXd jacobian;
  Identifiability identifiability;
};

LeastSquaresResult solve_least_squares(const LeastSquaresProblem& problem,
                                       const LeastSquaresOptions& options = {});

}  // namespace sjacert
