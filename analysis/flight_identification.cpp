#include "analysis/flight_identification.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "model/enum_names.hpp"
#include "model/gust.hpp"
#include "model/input_error.hpp"
#include "model/open_loop_plant.hpp"
#include "solvers/identification_residuals.hpp"
#include "solvers/student_t.hpp"

namespace sjacert {

namespace {

void validate(const FlightIdentificationOptions& o, const Scenario& sc, const FlightLog& log) {
  if (!(o.level > 0.0 && o.level < 1.0))
    throw InputError("--level", fmt::format("{:g} must lie strictly between 0 and 1 (0.95 = 95 %)", o.level));
  if (!(o.segment_duration >= 0.0) || !std::isfinite(o.segment_duration))
    throw InputError("--segment", fmt::format("{:g} must be positive (or 0: derived)", o.segment_duration));
  if (!(o.segment_growth_limit > 1.0) || !std::isfinite(o.segment_growth_limit))
    throw InputError("segment_growth_limit", fmt::format("{:g} must exceed 1", o.segment_growth_limit));
  if (!(o.step_factor > 0.0) || !std::isfinite(o.step_factor))
    throw InputError("step_factor", fmt::format("{:g} must be positive", o.step_factor));
  if (o.gust_scale == FitChoice::Fit && !sc.gust.enabled)
    throw InputError("--gust-scale", "the scenario " + sc.source + " has no gust whose amplitude could be fitted");
  if (auto reason = o.solver.invalid_reason()) throw InputError("solver options", *reason);
  if (log.x.cols() != sc.n() || log.v.cols() != sc.m())
    throw InputError(log.source, fmt::format("has {} states and {} arrays, the scenario {} has {} and {}",
                                             log.x.cols(), log.v.cols(), sc.source, sc.n(), sc.m()));
}

/// Sample index ranges [begin, end) of the segments: consecutive, at least two samples each.
std::vector<std::pair<Eigen::Index, Eigen::Index>> segment_ranges(const Eigen::VectorXd& t, double duration) {
  std::vector<std::pair<Eigen::Index, Eigen::Index>> out;
  const Eigen::Index K = t.size();
  Eigen::Index begin = 0;
  while (begin < K) {
    Eigen::Index end = begin + 1;
    while (end < K && t(end) < t(begin) + duration * (1.0 - 1e-9)) ++end;
    end = std::max(end, std::min(K, begin + kMinFlightSamples));
    out.emplace_back(begin, end);
    begin = end;
  }
  if (out.size() > 1 && out.back().second - out.back().first < kMinFlightSamples) {
    out[out.size() - 2].second = out.back().second;  // a short tail joins the previous segment
    out.pop_back();
  }
  return out;
}

}  // namespace

IdentificationResult identify_flight(const Scenario& sc, const FlightLog& log,
                                     const FlightIdentificationOptions& options) {
  validate(options, sc, log);
  const int n = sc.n(), m = sc.m();
  const Eigen::Index K = log.t.size();
  IdentificationResult result;
  result.method = IdentificationMethod::FlightOutputError;
  result.source = log.source;
  result.level = options.level;

  // Integration step and segment length from the spectrum of A.
  const Eigen::VectorXcd eig = sc.A.eigenvalues();
  const double spectral_radius = eig.cwiseAbs().maxCoeff();
  const double growth_rate = eig.real().maxCoeff();
  double max_dt = 0.0;
  for (Eigen::Index k = 0; k + 1 < K; ++k) max_dt = std::max(max_dt, log.t(k + 1) - log.t(k));
  const int substeps =
      std::max(1, static_cast<int>(std::ceil(max_dt * spectral_radius / options.step_factor - 1e-9)));
  const double log_duration = log.t(K - 1) - log.t(0);
  double duration = options.segment_duration;
  if (duration == 0.0)
    duration = growth_rate > 0.0 ? std::log(options.segment_growth_limit) / growth_rate : 2.0 * log_duration + 1.0;
  const auto ranges = segment_ranges(log.t, duration);
  result.segments = static_cast<int>(ranges.size());
  result.substeps = substeps;

  // Parameter blocks: θ1, θ2, s, then the initial state of every segment.
  LeastSquaresProblem problem;
  auto add_block = [&](std::string name, const Eigen::VectorXd& values, bool bounded, FitChoice choice) {
    ParameterBlock b;
    b.name = std::move(name);
    b.values.assign(values.data(), values.data() + values.size());
    if (bounded) b.lower.assign(static_cast<std::size_t>(values.size()), 0.0);
    b.freedom = choice == FitChoice::Fit ? ParameterFreedom::Free : ParameterFreedom::Held;
    problem.parameters.push_back(std::move(b));
  };
  add_block("theta1", sc.theta_hat.theta1, true, FitChoice::Fit);
  add_block("theta2", sc.theta_hat.theta2, true, options.theta2);
  add_block("gust_scale", Eigen::VectorXd::Ones(1), false, options.gust_scale);
  const Eigen::VectorXd g = sc.gust.enabled ? sc.gust.direction : Eigen::VectorXd::Zero(n);
  std::vector<std::shared_ptr<const OpenLoopSegment>> segments;
  for (const auto& [begin, end] : ranges) {
    const Eigen::Index len = end - begin;
    auto seg = std::make_shared<OpenLoopSegment>();
    seg->A = &sc.A;
    seg->B = &sc.B;
    seg->gust_direction = g;
    seg->t = log.t.segment(begin, len);
    seg->v = log.v.middleRows(begin, len);
    seg->substeps = substeps;
    seg->gust_profile = Eigen::MatrixXd::Zero(std::max<Eigen::Index>(len - 1, 0), 3 * substeps);
    if (sc.gust.enabled)
      for (Eigen::Index k = 0; k + 1 < len; ++k) {
        const double h = (seg->t(k + 1) - seg->t(k)) / substeps;
        for (int s = 0; s < substeps; ++s) {
          const double tau = seg->t(k) + s * h;
          seg->gust_profile(k, 3 * s) = gust_profile(sc.gust, tau).value;
          seg->gust_profile(k, 3 * s + 1) = gust_profile(sc.gust, tau + 0.5 * h).value;
          seg->gust_profile(k, 3 * s + 2) = gust_profile(sc.gust, tau + h).value;
        }
      }
    add_block(fmt::format("x0[{}]", segments.size() + 1), log.x.row(begin).transpose(), false, FitChoice::Fit);
    ResidualBlock rb;
    rb.function = open_loop_segment_residual(seg, log.x.middleRows(begin, len));
    rb.parameter_blocks = {0, 1, 2, static_cast<int>(problem.parameters.size()) - 1};
    problem.residuals.push_back(std::move(rb));
    segments.push_back(std::move(seg));
  }

  const LeastSquaresResult fit = solve_least_squares(problem, options.solver);
  result.solver = fit.summary;
  const Identifiability& id = fit.identifiability;
  result.free_parameters = id.free_coordinates;
  result.rank = id.rank;
  result.covariance = fit.covariance_message;
  double sum_f2 = 0.0;
  for (const Eigen::VectorXd& f : fit.residuals) {
    sum_f2 += f.squaredNorm();
    result.residuals += static_cast<int>(f.size());
  }
  result.rms_residual = std::sqrt(sum_f2 / result.residuals);
  double lag1 = 0.0;
  for (const Eigen::VectorXd& f : fit.residuals)  // sample-major: f(k n + i)
    for (Eigen::Index k = 0; k + n < f.size(); ++k) lag1 += f(k) * f(k + n);
  result.residual_lag1_correlation = sum_f2 > 0.0 ? lag1 / sum_f2 : 0.0;
  result.dof = result.residuals - id.rank;
  const double variance = result.dof > 0 ? sum_f2 / result.dof : std::numeric_limits<double>::quiet_NaN();
  result.sigma = std::sqrt(variance);
  if (result.dof > 0) result.t_quantile = student_t_quantile(0.5 * (1.0 + options.level), result.dof);

  // Per-parameter estimates: coordinates θ1 = 0..m−1, θ2 = m..2m−1, s = 2m.
  std::vector<std::string> not_identified;
  auto estimate = [&](int block, int i, const std::string& name) {
    ParameterEstimate p;
    const int c = fit.offsets[static_cast<std::size_t>(block)] + i;
    p.value = fit.values[static_cast<std::size_t>(block)][static_cast<std::size_t>(i)];
    if (problem.parameters[static_cast<std::size_t>(block)].freedom == ParameterFreedom::Held) {
      p.status = ParameterStatus::Held;
    } else if (!id.identifiable(c) || result.dof <= 0) {
      p.status = ParameterStatus::NotIdentifiable;
      not_identified.push_back(name);
    } else if (std::find(fit.at_bound.begin(), fit.at_bound.end(), c) != fit.at_bound.end()) {
      p.status = ParameterStatus::AtBound;
      not_identified.push_back(name + " (at its bound 0)");
    } else {
      p.status = ParameterStatus::Estimated;
      p.std_error = std::sqrt(fit.covariance(c, c) * variance);
      p.interval = {p.value - result.t_quantile * p.std_error, p.value + result.t_quantile * p.std_error};
    }
    return p;
  };
  for (int j = 0; j < m; ++j) {
    ArrayEstimate a;
    a.index = j + 1;
    a.theta1 = estimate(0, j, fmt::format("theta1[{}]", j + 1));
    a.theta2 = estimate(1, j, fmt::format("theta2[{}]", j + 1));
    if (a.theta1.status == ParameterStatus::Estimated && a.theta2.status == ParameterStatus::Estimated)
      a.correlation = fit.covariance(j, m + j) / std::sqrt(fit.covariance(j, j) * fit.covariance(m + j, m + j));
    result.arrays.push_back(std::move(a));
  }
  result.gust_scale = estimate(2, 0, "gust_scale");

  // Null directions restricted to (θ1, θ2, s), in relative units, orthonormalized.
  if (id.null_space.cols() > 0) {
    Eigen::MatrixXd N = id.null_space.topRows(2 * m + 1);
    for (int j = 0; j < m; ++j) {
      N.row(j) /= fit.values[0][static_cast<std::size_t>(j)];
      N.row(m + j) /= fit.values[1][static_cast<std::size_t>(j)];
    }
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(N, Eigen::ComputeThinU);
    for (Eigen::Index k = 0; k < svd.singularValues().size(); ++k) {
      if (!(svd.singularValues()(k) > options.solver.null_space_tolerance)) continue;
      const Eigen::VectorXd d = svd.matrixU().col(k);
      NullDirection nd;
      nd.theta1 = d.head(m);
      nd.theta2 = d.segment(m, m);
      nd.gust_scale = d(2 * m);
      result.null_space.push_back(std::move(nd));
    }
  }

  // The prediction with the estimates, for figures and residual plots.
  result.t = log.t;
  result.x_measured = log.x;
  result.x_model.resize(K, n);
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const auto [begin, end] = ranges[s];
    std::vector<double> x(static_cast<std::size_t>((end - begin) * n));
    predict_open_loop(*segments[s], fit.values[0].data(), fit.values[1].data(), fit.values[2][0],
                      fit.values[3 + s].data(), x.data());
    for (Eigen::Index k = begin; k < end; ++k)
      for (int i = 0; i < n; ++i) result.x_model(k, i) = x[static_cast<std::size_t>((k - begin) * n + i)];
  }

  std::string names;
  for (std::size_t i = 0; i < not_identified.size(); ++i) names += (i ? ", " : "") + not_identified[i];
  if (fit.summary.termination != LeastSquaresTermination::Converged) {
    result.status = IdentificationStatus::SolverFailed;
    result.message = fmt::format("the solver stopped ({}): {}", to_string(fit.summary.termination), fit.summary.message);
  } else if (!not_identified.empty()) {
    result.status = IdentificationStatus::NotIdentifiable;
    result.message = fmt::format("not identifiable from {}: {} (Jacobian rank {} of {} free parameters, {} null "
                                 "direction{} in theta)",
                                 log.source, names, id.rank, id.free_coordinates, result.null_space.size(),
                                 result.null_space.size() == 1 ? "" : "s");
  } else {
    result.status = IdentificationStatus::Identified;
    result.message = fmt::format("every fitted parameter identified from {} ({} samples, {} segments)", log.source,
                                 K, ranges.size());
  }
  return result;
}

}  // namespace sjacert
