#include "analysis/identification/bench_identification.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <fmt/format.h>

#include "model/input_error.hpp"
#include "model/validation.hpp"
#include "solvers/identification/identification_residuals.hpp"
#include "solvers/residual_whiteness.hpp"
#include "solvers/student_t.hpp"

namespace sjacert {

namespace {

/// Below this fraction of the RMS of √w·u the initial fit's robust σ̂ counts as zero (data
/// exact to rounding): the loss scale is then this floor, and any positive scale gives the
/// same fit.
constexpr double kExactDataFloor = 1e-9;

/// The estimated loss scale is re-estimated from the robust fit's residuals until it changes by
/// less than kScaleSettled (relative), at most kMaxScalePasses robust fits: the scale iteration
/// of M-estimation with a MAD scale (as in Venables & Ripley's rlm).  The initial fit's MAD
/// alone is inflated by the bias that outliers give the non-robust fit.
constexpr double kScaleSettled = 0.01;
constexpr int kMaxScalePasses = 10;

/// Weighted linear least squares of u = θ2 − θ1·(1/v): the starting point of the fits, moved
/// inside the bounds θ ≥ 0.
Eigen::Vector2d linear_start(const std::vector<BenchSample>& samples) {
  const auto N = static_cast<Eigen::Index>(samples.size());
  Eigen::MatrixXd X(N, 2);
  Eigen::VectorXd y(N);
  for (Eigen::Index i = 0; i < N; ++i) {
    const BenchSample& s = samples[static_cast<std::size_t>(i)];
    const double sw = std::sqrt(s.weight);
    X(i, 0) = -sw / s.v;
    X(i, 1) = sw;
    y(i) = sw * s.u;
  }
  Eigen::Vector2d theta = X.colPivHouseholderQr().solve(y);
  const double size = 1.0 + theta.cwiseAbs().maxCoeff();
  for (int k = 0; k < 2; ++k)
    if (!(theta(k) > 0.0)) theta(k) = 1e-9 * size;
  return theta;
}

struct ArrayProblem {
  LeastSquaresProblem problem;
  int samples = 0;
};

ArrayProblem array_problem(const std::vector<BenchSample>& samples, const Eigen::Vector2d& start,
                           double variance_ratio, RobustLoss loss, double loss_scale) {
  ArrayProblem ap;
  ap.samples = static_cast<int>(samples.size());
  ParameterBlock theta;
  theta.name = "theta";
  theta.values = {start(0), start(1)};
  theta.lower = {0.0, 0.0};
  ap.problem.parameters.push_back(std::move(theta));
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const BenchSample& s = samples[i];
    ResidualBlock rb;
    rb.loss = loss;
    rb.loss_scale = loss_scale;
    if (variance_ratio > 0.0) {
      ParameterBlock v_true;
      v_true.name = "v_true";
      v_true.values = {s.v};
      v_true.lower = {0.0};
      ap.problem.parameters.push_back(std::move(v_true));
      rb.function = sja_sample_residual_eiv(s.v, s.u, s.weight, variance_ratio);
      rb.parameter_blocks = {0, static_cast<int>(ap.problem.parameters.size()) - 1};
    } else {
      rb.function = sja_sample_residual(s.v, s.u, s.weight);
      rb.parameter_blocks = {0};
    }
    ap.problem.residuals.push_back(std::move(rb));
  }
  return ap;
}

int severity(LeastSquaresTermination t) {
  switch (t) {
    case LeastSquaresTermination::Converged: return 0;
    case LeastSquaresTermination::IterationLimit: return 1;
    case LeastSquaresTermination::Failure: return 2;
  }
  return 2;
}

}  // namespace

void BenchIdentificationOptions::validate() const {
  if (!(level > 0.0 && level < 1.0))
    fail_constraint("", "level", level, "must lie strictly between 0 and 1 (0.95 = 95 %)");
  if (!(loss_scale >= 0.0) || !std::isfinite(loss_scale))
    fail_constraint("", "loss_scale", loss_scale, "must be positive (or 0: estimated)");
  if (!(variance_ratio >= 0.0) || !std::isfinite(variance_ratio))
    fail_constraint("", "variance_ratio", variance_ratio, "must be non-negative (0: v exact)");
  if (!(outlier_weight > 0.0 && outlier_weight <= 1.0))
    fail_constraint("", "outlier_weight", outlier_weight, "must lie in (0, 1]");
  if (!(runs_level > 0.0 && runs_level < 1.0))
    fail_constraint("", "runs_level", runs_level, "must lie strictly between 0 and 1");
  if (auto reason = solver.invalid_reason()) throw InputError("solver options", *reason);
}

double robust_tuning_constant(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::None: return 0.0;
    case RobustLoss::Huber: return 1.345;
    case RobustLoss::Cauchy: return 2.3849;
  }
  return 0.0;
}

double robust_sigma(std::vector<double> r) {
  if (r.empty()) return 0.0;
  auto median = [](std::vector<double>& x) {
    const std::size_t h = x.size() / 2;
    std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(h), x.end());
    const double upper = x[h];
    if (x.size() % 2 == 1) return upper;
    const double lower = *std::max_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(h));
    return 0.5 * (lower + upper);
  };
  const double mid = median(r);
  for (double& x : r) x = std::fabs(x - mid);
  return 1.4826 * median(r);
}

IdentificationResult identify_bench(const BenchData& data, const BenchIdentificationOptions& options) {
  options.validate();
  IdentificationResult result;
  result.method = options.variance_ratio > 0.0 ? IdentificationMethod::BenchErrorsInVariables
                                               : IdentificationMethod::Bench;
  result.source = data.source;
  result.level = options.level;
  result.loss = options.loss;
  result.variance_ratio = options.variance_ratio;
  result.solver.termination = LeastSquaresTermination::Converged;
  const int m = static_cast<int>(data.arrays.size());
  double sum_sq_all = 0.0;
  int samples_all = 0;
  std::vector<std::string> not_identified, failed, rejected;

  for (int j = 0; j < m; ++j) {
    const std::vector<BenchSample>& samples = data.arrays[static_cast<std::size_t>(j)];
    const int N = static_cast<int>(samples.size());
    assert(N >= kMinBenchSamples);
    ArrayEstimate est;
    est.index = j + 1;
    est.samples = N;
    est.dof = N - 2;

    // 1. Initial fit without a robust loss.
    ArrayProblem ap = array_problem(samples, linear_start(samples), options.variance_ratio, RobustLoss::None, 1.0);
    LeastSquaresResult fit = solve_least_squares(ap.problem, options.solver);
    int iterations = fit.summary.iterations;
    // 2. The robust fit, its scale from the initial fit's residuals and then re-estimated from
    //    the robust fit's own until it settles.
    if (options.loss != RobustLoss::None) {
      double data_sq = 0.0;
      for (const BenchSample& s : samples) data_sq += s.weight * s.u * s.u;
      const double floor = kExactDataFloor * std::sqrt(data_sq / N);
      auto scale_of = [&](const LeastSquaresResult& f) {
        std::vector<double> r;
        for (const Eigen::VectorXd& ri : f.residuals) r.push_back(ri(0));
        return robust_tuning_constant(options.loss) * std::max(robust_sigma(r), floor);
      };
      const bool estimated = options.loss_scale == 0.0;
      double scale = estimated ? scale_of(fit) : options.loss_scale;
      for (int pass = 0; pass < kMaxScalePasses; ++pass) {
        LeastSquaresResult previous = std::move(fit);
        ap = array_problem(samples, Eigen::Vector2d(previous.values[0][0], previous.values[0][1]),
                           options.variance_ratio, options.loss, scale);
        if (options.variance_ratio > 0.0)
          for (std::size_t i = 0; i < samples.size(); ++i) ap.problem.parameters[i + 1].values = previous.values[i + 1];
        fit = solve_least_squares(ap.problem, options.solver);
        est.loss_scale = scale;  // the scale of the fit kept
        iterations += fit.summary.iterations;
        if (!estimated) break;
        const double next = scale_of(fit);
        if (std::fabs(next - scale) <= kScaleSettled * scale) break;
        scale = next;
      }
    }
    est.solver = fit.summary;
    est.solver.iterations = iterations;

    // 3. Residual variance.
    double sum_f2 = 0.0, sum_psi2 = 0.0, sum_dpsi = 0.0, sum_u2 = 0.0;
    std::vector<double> dpsi(samples.size());
    est.robust_weights.resize(samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const Eigen::VectorXd& f = fit.residuals[i];
      const double s = f.squaredNorm();
      const double rho1 = fit.rho1(static_cast<Eigen::Index>(i)), rho2 = fit.rho2(static_cast<Eigen::Index>(i));
      sum_f2 += s;
      sum_psi2 += rho1 * rho1 * s;
      dpsi[i] = rho1 + 2.0 * rho2 * s;
      sum_dpsi += dpsi[i];
      const double du = f(0) / std::sqrt(samples[i].weight);  // u − û, deg
      sum_u2 += du * du;
      est.robust_weights[i] = rho1;
      if (options.loss != RobustLoss::None && rho1 < options.outlier_weight) {
        est.outlier_samples.push_back(static_cast<int>(i));
        est.outlier_lines.push_back(samples[i].line);
      }
    }
    est.rms_residual = std::sqrt(sum_u2 / N);
    // Lack of fit: runs of the residual signs in the order of v.  Samples at one voltage have no
    // order among themselves: their mean residual stands for them (independent, zero-mean means
    // keep the test exact).
    std::vector<std::size_t> by_v(samples.size());
    for (std::size_t i = 0; i < by_v.size(); ++i) by_v[i] = i;
    std::sort(by_v.begin(), by_v.end(), [&](std::size_t a, std::size_t b) { return samples[a].v < samples[b].v; });
    std::vector<double> ordered;
    for (std::size_t i = 0; i < by_v.size();) {
      std::size_t end = i;
      double sum = 0.0;
      for (; end < by_v.size() && samples[by_v[end]].v == samples[by_v[i]].v; ++end) sum += fit.residuals[by_v[end]](0);
      ordered.push_back(sum / static_cast<double>(end - i));
      i = end;
    }
    est.residual_runs = runs_test(ordered);
    if (est.residual_runs.p_value < options.runs_level)
      rejected.push_back(fmt::format("array {} ({} runs of residual signs in the order of v where {:.1f} are expected "
                                     "for independent errors, p = {:.2g})",
                                     j + 1, est.residual_runs.runs, est.residual_runs.expected,
                                     est.residual_runs.p_value));
    sum_sq_all += sum_u2;
    samples_all += N;
    double variance = sum_f2 / est.dof;
    bool variance_defined = true;
    if (options.loss != RobustLoss::None) {
      const double mean_dpsi = sum_dpsi / N;
      double var_dpsi = 0.0;
      for (double d : dpsi) var_dpsi += (d - mean_dpsi) * (d - mean_dpsi);
      var_dpsi /= N;
      if (mean_dpsi > 0.0) {
        const double K = 1.0 + (2.0 / N) * var_dpsi / (mean_dpsi * mean_dpsi);
        variance = K * K * (sum_psi2 / est.dof) / (mean_dpsi * mean_dpsi);
      } else {
        variance_defined = false;
      }
    }
    est.sigma = std::sqrt(variance);
    est.t_quantile = student_t_quantile(0.5 * (1.0 + options.level), est.dof);

    // 4. Estimates, identifiability, standard errors and intervals.
    const Eigen::Matrix2d C = fit.covariance.topLeftCorner(2, 2) * variance;
    const Identifiability& id = fit.identifiability;
    ParameterEstimate* params[2] = {&est.theta1, &est.theta2};
    for (int k = 0; k < 2; ++k) {
      ParameterEstimate& p = *params[k];
      p.value = fit.values[0][static_cast<std::size_t>(k)];
      if (!id.identifiable(k)) {
        p.status = ParameterStatus::NotIdentifiable;
      } else if (std::find(fit.at_bound.begin(), fit.at_bound.end(), k) != fit.at_bound.end()) {
        p.status = ParameterStatus::AtBound;
      } else if (!variance_defined) {
        p.status = ParameterStatus::NotIdentifiable;
      } else {
        p.status = ParameterStatus::Estimated;
        p.std_error = std::sqrt(C(k, k));
        p.model_error = 0.0;  // the bench curve has no sampling error of its own
        p.interval = {p.value - est.t_quantile * p.std_error, p.value + est.t_quantile * p.std_error};
      }
    }
    if (est.theta1.status == ParameterStatus::Estimated && est.theta2.status == ParameterStatus::Estimated)
      est.correlation = C(0, 1) / std::sqrt(C(0, 0) * C(1, 1));
    if (id.rank < id.free_coordinates && (!id.identifiable(0) || !id.identifiable(1))) {
      // The θ part of the null space, in relative units.
      for (Eigen::Index c = 0; c < id.null_space.cols(); ++c) {
        Eigen::Vector2d d(id.null_space(0, c) / est.theta1.value, id.null_space(1, c) / est.theta2.value);
        if (!(d.norm() > 0.0) || !d.allFinite()) continue;
        d.normalize();
        NullDirection nd;
        nd.theta1 = Eigen::VectorXd::Zero(m);
        nd.theta2 = Eigen::VectorXd::Zero(m);
        nd.theta1(j) = d(0);
        nd.theta2(j) = d(1);
        result.null_space.push_back(std::move(nd));
      }
    }
    if (fit.covariance_status != CovarianceStatus::FullRank && result.covariance.empty())
      result.covariance = fmt::format("array {}: {}", j + 1, fit.covariance_message);
    result.free_parameters += id.free_coordinates;
    result.rank += id.rank;
    result.residuals += static_cast<int>(ap.problem.residuals.size()) * (options.variance_ratio > 0.0 ? 2 : 1);

    if (est.solver.termination != LeastSquaresTermination::Converged)
      failed.push_back(fmt::format("array {} ({})", j + 1, est.solver.message));
    for (int k = 0; k < 2; ++k)
      if (params[k]->status != ParameterStatus::Estimated)
        not_identified.push_back(fmt::format("theta{}[{}] ({})", k + 1, j + 1,
                                             params[k]->status == ParameterStatus::AtBound ? "at its bound 0"
                                             : !variance_defined ? "robust variance undefined"
                                                                 : "not identifiable"));
    if (severity(est.solver.termination) > severity(result.solver.termination)) {
      result.solver.termination = est.solver.termination;
      result.solver.message = est.solver.message;
    }
    result.solver.iterations += est.solver.iterations;
    result.solver.initial_cost += est.solver.initial_cost;
    result.solver.final_cost += est.solver.final_cost;
    result.arrays.push_back(std::move(est));
  }
  result.rms_residual = std::sqrt(sum_sq_all / samples_all);
  if (result.solver.message.empty()) result.solver.message = fmt::format("all {} fits converged", m);
  if (result.covariance.empty()) result.covariance = "ceres::Covariance (dense SVD), full rank for every array";

  auto join = [](const std::vector<std::string>& items) {
    std::string out;
    for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i];
    return out;
  };
  if (!failed.empty()) {
    result.status = IdentificationStatus::SolverFailed;
    result.message = "the solver did not converge for " + join(failed);
  } else if (!rejected.empty()) {
    result.status = IdentificationStatus::ModelRejected;
    result.message = "the residuals reject model (2) for " + join(rejected) + " of " + data.source +
                     ": the curve u = theta2 - theta1/v misses the data's shape; no interval is valid";
    for (ArrayEstimate& a : result.arrays)
      for (ParameterEstimate* p : {&a.theta1, &a.theta2}) p->interval = {};
  } else if (!not_identified.empty()) {
    result.status = IdentificationStatus::NotIdentifiable;
    result.message = "not identified from " + data.source + ": " + join(not_identified);
  } else {
    result.status = IdentificationStatus::Identified;
    result.message = fmt::format("theta1 and theta2 of all {} arrays identified from {} ({} samples)", m,
                                 data.source, samples_all);
  }
  return result;
}

}  // namespace sjacert
