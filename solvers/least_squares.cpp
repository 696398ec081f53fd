#include "solvers/least_squares.hpp"

#include <cassert>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>

#include <ceres/ceres.h>
#include <ceres/covariance.h>
#include <fmt/format.h>
#include <glog/logging.h>

namespace sjacert {

namespace {

/// Our ResidualFunction seen as a ceres::CostFunction.
class CostAdapter final : public ceres::CostFunction {
 public:
  explicit CostAdapter(std::shared_ptr<const ResidualFunction> f) : f_(std::move(f)) {
    set_num_residuals(f_->residual_count());
    *mutable_parameter_block_sizes() = f_->parameter_block_sizes();
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    return f_->evaluate(parameters, residuals, jacobians);
  }

 private:
  std::shared_ptr<const ResidualFunction> f_;
};

ceres::LossFunction* make_loss(RobustLoss loss, double scale) {
  switch (loss) {
    case RobustLoss::None: return nullptr;
    case RobustLoss::Huber: return new ceres::HuberLoss(scale);
    case RobustLoss::Cauchy: return new ceres::CauchyLoss(scale);
  }
  return nullptr;
}

LeastSquaresTermination termination_of(ceres::TerminationType t) {
  switch (t) {
    case ceres::CONVERGENCE:
    case ceres::USER_SUCCESS: return LeastSquaresTermination::Converged;
    case ceres::NO_CONVERGENCE: return LeastSquaresTermination::IterationLimit;
    case ceres::FAILURE:
    case ceres::USER_FAILURE: return LeastSquaresTermination::Failure;
  }
  return LeastSquaresTermination::Failure;
}

Eigen::MatrixXd dense(const ceres::CRSMatrix& crs) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[static_cast<std::size_t>(r)]; k < crs.rows[static_cast<std::size_t>(r) + 1]; ++k)
      J(r, crs.cols[static_cast<std::size_t>(k)]) = crs.values[static_cast<std::size_t>(k)];
  return J;
}

/// Keeps Ceres's glog output off stderr (see the header), once per process.
void quiet_solver_logging() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (google::IsGoogleLoggingInitialized()) FLAGS_stderrthreshold = google::GLOG_FATAL;
    else FLAGS_minloglevel = google::GLOG_FATAL;
  });
}

/// A message of Ceres as one line: blank runs (newlines included) become one space, a memory
/// address becomes the name of the parameter block at it (or "a parameter block"), and the C
/// library's "nan"/"-nan" becomes "NaN".
std::string clean_message(const std::string& text, const std::map<std::uintptr_t, std::string>& blocks) {
  std::string out;
  std::size_t i = 0;
  auto word_start = [&](std::size_t k) { return k == 0 || !std::isalnum(static_cast<unsigned char>(text[k - 1])); };
  auto word_end = [&](std::size_t k) { return k >= text.size() || !std::isalnum(static_cast<unsigned char>(text[k])); };
  while (i < text.size()) {
    const char c = text[i];
    if (std::isspace(static_cast<unsigned char>(c))) {
      if (!out.empty() && out.back() != ' ') out += ' ';
      ++i;
      continue;
    }
    if (c == '0' && i + 2 < text.size() && (text[i + 1] == 'x' || text[i + 1] == 'X') && word_start(i) &&
        std::isxdigit(static_cast<unsigned char>(text[i + 2]))) {
      std::size_t j = i + 2;
      while (j < text.size() && std::isxdigit(static_cast<unsigned char>(text[j]))) ++j;
      const std::uintptr_t address = std::stoull(text.substr(i + 2, std::min<std::size_t>(j - i - 2, 16)), nullptr, 16);
      const auto it = blocks.find(address);
      out += it != blocks.end() ? "'" + it->second + "'" : std::string("a parameter block");
      i = j;
      continue;
    }
    const bool minus = c == '-' && text.compare(i + 1, 3, "nan") == 0;
    const std::size_t at = minus ? i + 1 : i;
    if (word_start(i) && text.compare(at, 3, "nan") == 0 && word_end(at + 3)) {
      out += "NaN";
      i = at + 3;
      continue;
    }
    out += c;
    ++i;
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

}  // namespace

std::array<double, 3> robust_loss_derivatives(RobustLoss loss, double scale, double s) {
  std::array<double, 3> rho{s, 1.0, 0.0};
  if (loss == RobustLoss::None) return rho;
  std::unique_ptr<ceres::LossFunction> f(make_loss(loss, scale));
  f->Evaluate(s, rho.data());
  return rho;
}

std::optional<std::string> LeastSquaresOptions::invalid_reason() const {
  auto positive = [](const char* field, double v) -> std::optional<std::string> {
    if (v > 0.0 && std::isfinite(v)) return std::nullopt;
    return fmt::format("{} = {:g} must be positive and finite", field, v);
  };
  if (max_iterations < 1) return fmt::format("max_iterations = {} must be at least 1", max_iterations);
  for (auto reason : {positive("function_tolerance", function_tolerance),
                      positive("gradient_tolerance", gradient_tolerance),
                      positive("parameter_tolerance", parameter_tolerance),
                      positive("min_reciprocal_condition", min_reciprocal_condition),
                      positive("null_space_tolerance", null_space_tolerance)})
    if (reason) return reason;
  if (!(min_reciprocal_condition < 1.0))
    return fmt::format("min_reciprocal_condition = {:g} must be below 1", min_reciprocal_condition);
  if (threads < 1) return fmt::format("threads = {} must be at least 1", threads);
  return std::nullopt;
}

LeastSquaresResult solve_least_squares(const LeastSquaresProblem& lsp, const LeastSquaresOptions& options) {
  assert(!options.invalid_reason());
  quiet_solver_logging();
  LeastSquaresResult result;
  const std::size_t blocks = lsp.parameters.size();
  result.values.resize(blocks);
  result.offsets.resize(blocks);
  int coordinates = 0;
  for (std::size_t b = 0; b < blocks; ++b) {
    result.values[b] = lsp.parameters[b].values;
    result.offsets[b] = coordinates;
    coordinates += static_cast<int>(lsp.parameters[b].values.size());
  }

  // Initial values Ceres would refuse (with a message that prints the block's address): a
  // status of our own, naming the block, and residuals of NaN so that callers can read them.
  for (const ParameterBlock& pb : lsp.parameters)
    for (std::size_t i = 0; i < pb.values.size(); ++i) {
      const double x = pb.values[i];
      const double lo = pb.lower.empty() ? -std::numeric_limits<double>::infinity() : pb.lower[i];
      const double hi = pb.upper.empty() ? std::numeric_limits<double>::infinity() : pb.upper[i];
      if (std::isfinite(x) && lo <= x && x <= hi) continue;
      result.summary.termination = LeastSquaresTermination::Failure;
      result.summary.message =
          std::isfinite(x) ? fmt::format("the initial value {:g} of {}[{}] lies outside its bounds [{:g}, {:g}]", x,
                                         pb.name, i, lo, hi)
                           : fmt::format("the initial value of {}[{}] is not finite", pb.name, i);
      result.summary.initial_cost = result.summary.final_cost = std::numeric_limits<double>::quiet_NaN();
      for (const ResidualBlock& rb : lsp.residuals)
        result.residuals.push_back(Eigen::VectorXd::Constant(rb.function->residual_count(),
                                                             std::numeric_limits<double>::quiet_NaN()));
      result.rho1 = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(lsp.residuals.size()));
      result.rho2 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(lsp.residuals.size()));
      result.covariance_status = CovarianceStatus::Failed;
      result.covariance_message = "no covariance: the solver did not start";
      result.covariance = Eigen::MatrixXd::Zero(coordinates, coordinates);
      result.identifiability.null_share = Eigen::VectorXd::Ones(coordinates);
      result.identifiability.tolerance = options.null_space_tolerance;
      return result;
    }

  ceres::Problem problem;
  std::map<std::uintptr_t, std::string> block_names;
  for (std::size_t b = 0; b < blocks; ++b)
    block_names[reinterpret_cast<std::uintptr_t>(result.values[b].data())] = lsp.parameters[b].name;
  std::vector<double*> free_blocks;
  std::vector<int> free_block_index;
  for (std::size_t b = 0; b < blocks; ++b) {
    const ParameterBlock& pb = lsp.parameters[b];
    double* data = result.values[b].data();
    const int size = static_cast<int>(pb.values.size());
    assert(size > 0);
    problem.AddParameterBlock(data, size);
    assert(pb.lower.empty() || pb.lower.size() == pb.values.size());
    assert(pb.upper.empty() || pb.upper.size() == pb.values.size());
    for (int i = 0; i < size; ++i) {
      if (!pb.lower.empty() && std::isfinite(pb.lower[static_cast<std::size_t>(i)]))
        problem.SetParameterLowerBound(data, i, pb.lower[static_cast<std::size_t>(i)]);
      if (!pb.upper.empty() && std::isfinite(pb.upper[static_cast<std::size_t>(i)]))
        problem.SetParameterUpperBound(data, i, pb.upper[static_cast<std::size_t>(i)]);
    }
    if (pb.freedom == ParameterFreedom::Held) {
      problem.SetParameterBlockConstant(data);
    } else {
      free_blocks.push_back(data);
      free_block_index.push_back(static_cast<int>(b));
    }
  }
  assert(!free_blocks.empty());

  std::vector<ceres::ResidualBlockId> ids;
  ids.reserve(lsp.residuals.size());
  for (const ResidualBlock& rb : lsp.residuals) {
    assert(rb.function && rb.function->parameter_block_sizes().size() == rb.parameter_blocks.size());
    std::vector<double*> params;
    for (int b : rb.parameter_blocks) params.push_back(result.values[static_cast<std::size_t>(b)].data());
    ids.push_back(problem.AddResidualBlock(new CostAdapter(rb.function), make_loss(rb.loss, rb.loss_scale), params));
  }

  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.num_threads = options.threads;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  result.summary.termination = termination_of(summary.termination_type);
  result.summary.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  result.summary.initial_cost = summary.initial_cost;
  result.summary.final_cost = summary.final_cost;
  result.summary.message = clean_message(summary.message, block_names);

  // Residuals and loss derivatives at the solution.
  result.residuals.resize(lsp.residuals.size());
  result.rho1.resize(static_cast<Eigen::Index>(lsp.residuals.size()));
  result.rho2.resize(static_cast<Eigen::Index>(lsp.residuals.size()));
  for (std::size_t r = 0; r < lsp.residuals.size(); ++r) {
    const ResidualBlock& rb = lsp.residuals[r];
    Eigen::VectorXd f(rb.function->residual_count());
    double cost = 0.0;
    problem.EvaluateResidualBlock(ids[r], false, &cost, f.data(), nullptr);
    const auto rho = robust_loss_derivatives(rb.loss, rb.loss_scale, f.squaredNorm());
    result.rho1(static_cast<Eigen::Index>(r)) = rho[1];
    result.rho2(static_cast<Eigen::Index>(r)) = rho[2];
    result.residuals[r] = std::move(f);
  }
  for (std::size_t b = 0; b < blocks; ++b) {
    const ParameterBlock& pb = lsp.parameters[b];
    for (std::size_t i = 0; i < pb.values.size(); ++i) {
      const double x = result.values[b][i];
      const bool low = !pb.lower.empty() && x <= pb.lower[i];
      const bool high = !pb.upper.empty() && x >= pb.upper[i];
      if (low || high) result.at_bound.push_back(result.offsets[b] + static_cast<int>(i));
    }
  }

  // Identifiability: SVD of the column-scaled Jacobian over the free coordinates.
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = free_blocks;
  eo.apply_loss_function = options.covariance_jacobian == CovarianceJacobian::Robustified;
  eo.num_threads = options.threads;
  ceres::CRSMatrix crs;
  double cost = 0.0;
  if (!problem.Evaluate(eo, &cost, nullptr, nullptr, &crs)) {
    result.covariance_status = CovarianceStatus::Failed;
    result.covariance_message = "the Jacobian could not be evaluated at the solution";
    result.covariance = Eigen::MatrixXd::Zero(coordinates, coordinates);
    result.identifiability.null_share = Eigen::VectorXd::Ones(coordinates);
    result.identifiability.tolerance = options.null_space_tolerance;
    return result;
  }
  const Eigen::MatrixXd J = dense(crs);
  const Eigen::Index free_count = J.cols();
  std::vector<int> free_coordinate;  // free column -> global coordinate
  for (int b : free_block_index)
    for (std::size_t i = 0; i < lsp.parameters[static_cast<std::size_t>(b)].values.size(); ++i)
      free_coordinate.push_back(result.offsets[static_cast<std::size_t>(b)] + static_cast<int>(i));
  result.jacobian = Eigen::MatrixXd::Zero(J.rows(), coordinates);
  for (Eigen::Index j = 0; j < free_count; ++j) result.jacobian.col(free_coordinate[static_cast<std::size_t>(j)]) = J.col(j);
  Eigen::VectorXd column_scale(free_count);
  for (Eigen::Index j = 0; j < free_count; ++j) {
    const double norm = J.col(j).norm();
    column_scale(j) = norm > 0.0 ? norm : 1.0;  // a zero column stays zero: a null direction
  }
  const Eigen::MatrixXd Js = J * column_scale.cwiseInverse().asDiagonal();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Js, Eigen::ComputeFullV);
  Eigen::VectorXd sv = svd.singularValues();
  if (sv.size() < free_count) {  // fewer residuals than coordinates: the rest are zero
    Eigen::VectorXd all = Eigen::VectorXd::Zero(free_count);
    all.head(sv.size()) = sv;
    sv = all;
  }
  const double sv_max = sv.size() > 0 ? sv(0) : 0.0;
  const double threshold = std::sqrt(options.min_reciprocal_condition);
  int rank = 0;
  for (Eigen::Index k = 0; k < free_count; ++k)
    if (sv_max > 0.0 && sv(k) / sv_max >= threshold) ++rank;
  Identifiability& id = result.identifiability;
  id.free_coordinates = static_cast<int>(free_count);
  id.rank = rank;
  id.tolerance = options.null_space_tolerance;
  id.singular_values = sv_max > 0.0 ? Eigen::VectorXd(sv / sv_max) : sv;
  const Eigen::Index nullity = free_count - rank;
  const Eigen::MatrixXd Y = svd.matrixV().rightCols(nullity);  // orthonormal, scaled coordinates
  id.null_share = Eigen::VectorXd::Zero(coordinates);
  id.null_space = Eigen::MatrixXd::Zero(coordinates, nullity);
  // With no null space Y has no columns (and no storage: a row of it would offset a null
  // pointer), and every share is 0.
  for (Eigen::Index j = 0; j < free_count && nullity > 0; ++j) {
    const int c = free_coordinate[static_cast<std::size_t>(j)];
    id.null_share(c) = Y.row(j).norm();
    // δp = S y with S = diag(1/column norm): the direction in the parameters' own units.
    id.null_space.row(c) = Y.row(j) / column_scale(j);
  }
  for (Eigen::Index k = 0; k < nullity; ++k) id.null_space.col(k).normalize();

  // Covariance (JᵀJ)⁺ by ceres::Covariance (DENSE_SVD), dropping the null space found above.
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.min_reciprocal_condition_number = options.min_reciprocal_condition;
  co.null_space_rank = static_cast<int>(nullity);
  co.apply_loss_function = eo.apply_loss_function;
  co.num_threads = options.threads;
  ceres::Covariance covariance(co);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (std::size_t a = 0; a < free_blocks.size(); ++a)
    for (std::size_t b = a; b < free_blocks.size(); ++b) pairs.emplace_back(free_blocks[a], free_blocks[b]);
  result.covariance = Eigen::MatrixXd::Zero(coordinates, coordinates);
  if (covariance.Compute(pairs, &problem)) {
    for (std::size_t a = 0; a < free_blocks.size(); ++a) {
      const auto ba = static_cast<std::size_t>(free_block_index[a]);
      const auto sa = static_cast<Eigen::Index>(result.values[ba].size());
      for (std::size_t b = a; b < free_blocks.size(); ++b) {
        const auto bb = static_cast<std::size_t>(free_block_index[b]);
        const auto sb = static_cast<Eigen::Index>(result.values[bb].size());
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> block(sa, sb);
        covariance.GetCovarianceBlock(free_blocks[a], free_blocks[b], block.data());
        result.covariance.block(result.offsets[ba], result.offsets[bb], sa, sb) = block;
        result.covariance.block(result.offsets[bb], result.offsets[ba], sb, sa) = block.transpose();
      }
    }
    result.covariance_status = nullity == 0 ? CovarianceStatus::FullRank : CovarianceStatus::RankDeficient;
    result.covariance_message =
        nullity == 0 ? fmt::format("ceres::Covariance (dense SVD), full rank ({} free coordinates)", free_count)
                     : fmt::format("ceres::Covariance (dense SVD), rank {} of {}: pseudo-inverse with {} null "
                                   "direction{} dropped",
                                   rank, free_count, nullity, nullity == 1 ? "" : "s");
  } else {
    // Ceres applies its rank test to the unscaled JᵀJ, which parameters of very different
    // units can fail although the scaled one passes; the pseudo-inverse from the scaled SVD is
    // then the same generalized inverse on the identifiable directions.
    Eigen::VectorXd inv = Eigen::VectorXd::Zero(free_count);
    for (Eigen::Index k = 0; k < rank; ++k) inv(k) = 1.0 / (sv(k) * sv(k));
    const Eigen::MatrixXd V = svd.matrixV();
    const Eigen::MatrixXd Cs = V * inv.asDiagonal() * V.transpose();
    for (Eigen::Index a = 0; a < free_count; ++a)
      for (Eigen::Index b = 0; b < free_count; ++b)
        result.covariance(free_coordinate[static_cast<std::size_t>(a)], free_coordinate[static_cast<std::size_t>(b)]) =
            Cs(a, b) / (column_scale(a) * column_scale(b));
    result.covariance_status = nullity == 0 ? CovarianceStatus::FullRank : CovarianceStatus::RankDeficient;
    result.covariance_message = fmt::format(
        "rank {} of {}; ceres::Covariance declined the unscaled Jacobian, pseudo-inverse from the "
        "column-scaled SVD", rank, free_count);
  }
  return result;
}

}  // namespace sjacert
