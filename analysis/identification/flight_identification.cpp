#include "analysis/identification/flight_identification.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include <fmt/format.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "model/enum_names.hpp"
#include "model/gust.hpp"
#include "model/input_error.hpp"
#include "model/validation.hpp"
#include "solvers/identification/identification_residuals.hpp"
#include "solvers/student_t.hpp"

namespace sjacert {

void FlightIdentificationOptions::validate() const {
  if (!(level > 0.0 && level < 1.0)) fail_constraint("", "level", level, "must lie strictly between 0 and 1 (0.95 = 95 %)");
  if (!(step_factor > 0.0) || !std::isfinite(step_factor)) fail_constraint("", "step_factor", step_factor, "must be positive");
  if (!(max_step >= 0.0) || !std::isfinite(max_step))
    fail_constraint("", "max_step", max_step, "must be positive (or 0: no limit)");
  require_at_least("", "max_steps", static_cast<double>(max_steps), 1.0);
  if (!(alignment_factor > 0.0) || !std::isfinite(alignment_factor))
    fail_constraint("", "alignment_factor", alignment_factor, "must be positive");
  if (!(min_dof_per_parameter >= 0.0) || !std::isfinite(min_dof_per_parameter))
    fail_constraint("", "min_dof_per_parameter", min_dof_per_parameter, "must be non-negative");
  if (!(max_residual_persistence > -1.0 && max_residual_persistence <= 1.0))
    fail_constraint("", "max_residual_persistence", max_residual_persistence, "must lie in (-1, 1]");
  if (auto reason = solver.invalid_reason()) throw InputError("solver options", *reason);
}

namespace {

/// What the options' own validation cannot see: the scenario and the log they are used with.
void validate_inputs(const FlightIdentificationOptions& o, const Scenario& sc, const FlightLog& log) {
  if (o.gust_scale == FitChoice::Fit && !sc.gust.enabled)
    fail_constraint("", "gust_scale", "fit", "the scenario " + sc.source + " has no gust whose amplitude could be fitted");
  if (log.x.cols() != sc.n() || log.v.cols() != sc.m())
    throw InputError(log.source, fmt::format("has {} states and {} arrays, the scenario {} has {} and {}",
                                             log.x.cols(), log.v.cols(), sc.source, sc.n(), sc.m()));
  if (log.t.size() < kMinFlightSamples || log.x.rows() != log.t.size() || log.v.rows() != log.t.size())
    throw InputError(log.source, fmt::format("{} samples, at least {} are needed", log.t.size(), kMinFlightSamples));
}

/// "file:line" of sample k (or its index when the log has no lines).
std::string sample_where(const FlightLog& log, Eigen::Index k) {
  if (static_cast<std::size_t>(k) < log.lines.size())
    return fmt::format("{}:{}", log.source, log.lines[static_cast<std::size_t>(k)]);
  return fmt::format("{}: sample {}", log.source, k + 1);
}

/// Intervals equal within this relative difference share a discretization: the difference
/// changes the prediction by about 1e-9·|A Δ| of the state, far below any error of the hold.
constexpr double kSameInterval = 1e-9;

/// Newey and West's (1994) fixed lag rule for the Bartlett kernel, 4 (N/100)^{2/9}.
int newey_west_lags(Eigen::Index intervals) {
  return static_cast<int>(std::floor(4.0 * std::pow(static_cast<double>(intervals) / 100.0, 2.0 / 9.0)));
}

}  // namespace

SampledPlant sampled_plant(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double dt) {
  const Eigen::Index n = A.rows(), m = B.cols();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 2 * m, n + 2 * m);
  M.topLeftCorner(n, n) = A * dt;
  M.block(0, n, n, m) = B * dt;
  M.block(n, n + m, m, m).setIdentity();  // (I/dt)·dt
  const Eigen::MatrixXd E = M.exp();
  SampledPlant p;
  p.Phi = E.topLeftCorner(n, n);
  p.Gamma0 = E.block(0, n, n, m);
  p.Gamma1 = E.block(0, n + m, n, m);
  return p;
}

IdentificationResult identify_flight(const Scenario& sc, const FlightLog& log,
                                     const FlightIdentificationOptions& options) {
  options.validate();
  validate_inputs(options, sc, log);
  const int n = sc.n(), m = sc.m();
  const Eigen::Index K = log.t.size();
  IdentificationResult result;
  result.method = IdentificationMethod::FlightPredictionError;
  result.source = log.source;
  result.level = options.level;

  // --- The gust integral's step and the budget of work, before any of it is done.
  const double spectral_radius = sc.A.eigenvalues().cwiseAbs().maxCoeff();
  double h_max = spectral_radius > 0.0 ? options.step_factor / spectral_radius : std::numeric_limits<double>::infinity();
  if (options.max_step > 0.0) h_max = std::min(h_max, options.max_step);
  const Eigen::VectorXd dt = log.t.tail(K - 1) - log.t.head(K - 1);
  auto steps_of = [&](double d) {
    const double steps = std::isfinite(h_max) ? std::ceil(d / h_max * (1.0 - 1e-12)) : 0.0;
    return std::max(static_cast<double>(kMinQuadratureSteps), steps);
  };
  double total_steps = 0.0;
  Eigen::Index longest = 0;
  for (Eigen::Index k = 0; k + 1 < K; ++k) {
    total_steps += steps_of(dt(k));  // the grid of the gust integral, counted with or without a gust
    if (dt(k) > dt(longest)) longest = k;
  }
  if (!(total_steps <= static_cast<double>(options.max_steps)))
    throw InputError(sample_where(log, longest + 1),
                     fmt::format("the log needs {:.3g} integration steps of at most {:.3g} s (the scenario's "
                                 "simulation.step and 0.1/spectral radius of A), more than simulation.max_steps = "
                                 "{}; its longest interval, {:.6g} s from the previous sample, alone needs {:.3g} "
                                 "(a gap in the record?)",
                                 total_steps, h_max, options.max_steps, dt(longest), steps_of(dt(longest))));
  const double jacobian_entries = static_cast<double>(K - 1) * n * (2 * m + 1);
  if (jacobian_entries > kMaxJacobianEntries)
    throw InputError(log.source, fmt::format("{} samples need a Jacobian of {:.3g} entries ({:.2g} GB), more than the "
                                             "{:.3g} this fit allows: identify from a shorter log",
                                             K, jacobian_entries, jacobian_entries * 8e-9, kMaxJacobianEntries));
  result.record_interval = dt.maxCoeff();
  result.quadrature_steps = sc.gust.enabled ? static_cast<long long>(total_steps) : 0;
  if (sc.gust.enabled) result.quadrature_step = std::min(h_max, dt.maxCoeff() / kMinQuadratureSteps);

  // --- The discrete model of the log: one discretization per distinct interval, the unit
  //     gust's term p_k by RK4 on ṗ = A p + g φ(t), p(t_k) = 0 (it depends on no unknown).
  auto sampled = std::make_shared<SampledLog>();
  std::map<double, int> plant_index;  // by dt
  sampled->plant_of.resize(static_cast<std::size_t>(K - 1));
  for (Eigen::Index k = 0; k + 1 < K; ++k) {
    const double d = dt(k);
    auto it = plant_index.lower_bound(d * (1.0 - kSameInterval));
    if (it == plant_index.end() || it->first > d * (1.0 + kSameInterval)) {
      SampledPlant plant = sampled_plant(sc.A, sc.B, d);
      if (!plant.Phi.allFinite() || !plant.Gamma0.allFinite() || !plant.Gamma1.allFinite())
        throw InputError(sample_where(log, k + 1),
                         fmt::format("over the {:.6g} s from the previous sample the open-loop plant grows beyond "
                                     "the range of a double (a gap in the record?)",
                                     d));
      it = plant_index.emplace(d, static_cast<int>(sampled->plants.size())).first;
      sampled->plants.push_back(std::move(plant));
    }
    sampled->plant_of[static_cast<std::size_t>(k)] = it->second;
  }
  sampled->x = log.x;
  sampled->w = log.v.cwiseInverse();
  sampled->gust = Eigen::MatrixXd::Zero(K - 1, n);
  if (sc.gust.enabled) {
    const Eigen::VectorXd& g = sc.gust.direction;
    for (Eigen::Index k = 0; k + 1 < K; ++k) {
      const int steps = static_cast<int>(steps_of(dt(k)));
      const double h = dt(k) / steps;
      Eigen::VectorXd p = Eigen::VectorXd::Zero(n);
      for (int q = 0; q < steps; ++q) {
        const double tau = log.t(k) + q * h;
        const double phi0 = gust_value(sc.gust, tau), phim = gust_value(sc.gust, tau + 0.5 * h),
                     phi1 = gust_value(sc.gust, tau + h);
        const Eigen::VectorXd k1 = sc.A * p + g * phi0;
        const Eigen::VectorXd k2 = sc.A * (p + 0.5 * h * k1) + g * phim;
        const Eigen::VectorXd k3 = sc.A * (p + 0.5 * h * k2) + g * phim;
        const Eigen::VectorXd k4 = sc.A * (p + h * k3) + g * phi1;
        p += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      }
      sampled->gust.row(k) = p.transpose();
    }
  }

  // --- The fit: blocks θ1, θ2, s and one residual block over every interval.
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
  ResidualBlock rb;
  rb.function = one_step_residual(sampled);
  rb.parameter_blocks = {0, 1, 2};
  problem.residuals.push_back(std::move(rb));

  const LeastSquaresResult fit = solve_least_squares(problem, options.solver);
  result.solver = fit.summary;
  const Identifiability& id = fit.identifiability;
  result.free_parameters = id.free_coordinates;
  result.rank = id.rank;
  result.covariance = fit.covariance_message;
  const Eigen::VectorXd& f = fit.residuals.front();  // interval-major: f(k n + i)
  result.residuals = static_cast<int>(f.size());
  result.residual_norm = f.norm();
  result.rms_residual = std::sqrt(f.squaredNorm() / result.residuals);
  std::vector<Eigen::VectorXd> series;  // one per state
  for (int i = 0; i < n; ++i)
    series.push_back(Eigen::Map<const Eigen::VectorXd, 0, Eigen::InnerStride<>>(f.data() + i, K - 1,
                                                                                 Eigen::InnerStride<>(n)));
  result.whiteness = lag1_autocorrelation_test(series);
  result.residual_lag1_correlation = result.whiteness.correlation;
  result.dof = result.residuals - id.rank;
  result.sigma = result.dof > 0 ? std::sqrt(f.squaredNorm() / result.dof) : std::numeric_limits<double>::quiet_NaN();
  if (result.dof > 0) result.t_quantile = student_t_quantile(0.5 * (1.0 + options.level), result.dof);

  // --- Newey–West covariance C S C, S = Σ_{|h| ≤ L} w_h Σ_k s_k s_{k+h}ᵀ, s_k = J_kᵀ f_k (the
  //     score of interval k), w_h = 1 − |h|/(L + 1).
  const Eigen::Index P = fit.covariance.rows();
  Eigen::MatrixXd V = Eigen::MatrixXd::Constant(P, P, std::numeric_limits<double>::quiet_NaN());
  const bool have_jacobian = fit.jacobian.rows() == result.residuals && fit.jacobian.cols() == P;
  if (have_jacobian) {
    result.hac_bandwidth = newey_west_lags(K - 1);
    Eigen::MatrixXd scores(P, K - 1);
    for (Eigen::Index k = 0; k + 1 < K; ++k)
      scores.col(k) = fit.jacobian.middleRows(k * n, n).transpose() * f.segment(k * n, n);
    Eigen::MatrixXd S = scores * scores.transpose();
    for (int h = 1; h <= result.hac_bandwidth && h < K - 1; ++h) {
      const Eigen::MatrixXd G = scores.leftCols(K - 1 - h) * scores.rightCols(K - 1 - h).transpose();
      S += (1.0 - h / (result.hac_bandwidth + 1.0)) * (G + G.transpose());
    }
    V = fit.covariance * S * fit.covariance;
  }

  // --- Per-parameter estimates: coordinates θ1 = 0..m−1, θ2 = m..2m−1, s = 2m.
  const bool converged = fit.summary.termination == LeastSquaresTermination::Converged;
  const double dof_needed = options.min_dof_per_parameter * id.rank;
  const bool enough_dof = result.dof > 0 && result.dof >= dof_needed;
  std::vector<std::string> not_identified;
  std::vector<ParameterEstimate> estimates(static_cast<std::size_t>(2 * m + 1));
  for (int c = 0; c <= 2 * m; ++c) {
    const int block = c < m ? 0 : c < 2 * m ? 1 : 2;
    const int i = c < m ? c : c < 2 * m ? c - m : 0;
    const std::string name = block == 2 ? "gust_scale" : fmt::format("theta{}[{}]", block + 1, i + 1);
    ParameterEstimate& p = estimates[static_cast<std::size_t>(c)];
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
      p.std_error = std::sqrt(V(c, c));
      // The model-error allowance κ·‖g_c‖·‖f‖, ‖g_c‖ = sqrt((JᵀJ)⁻¹_cc) (header).
      p.model_error = options.alignment_factor * std::sqrt(fit.covariance(c, c)) * result.residual_norm;
      const double half = std::max(result.t_quantile * p.std_error, p.model_error);
      if (converged && enough_dof && std::isfinite(half)) p.interval = {p.value - half, p.value + half};
    }
  }
  for (int j = 0; j < m; ++j) {
    ArrayEstimate a;
    a.index = j + 1;
    a.theta1 = estimates[static_cast<std::size_t>(j)];
    a.theta2 = estimates[static_cast<std::size_t>(m + j)];
    if (a.theta1.status == ParameterStatus::Estimated && a.theta2.status == ParameterStatus::Estimated)
      a.correlation = fit.covariance(j, m + j) / std::sqrt(fit.covariance(j, j) * fit.covariance(m + j, m + j));
    result.arrays.push_back(std::move(a));
  }
  result.gust_scale = estimates[static_cast<std::size_t>(2 * m)];

  // --- Null directions restricted to (θ1, θ2, s), in relative units, orthonormalized.
  if (id.null_space.cols() > 0) {
    Eigen::MatrixXd N = id.null_space.topRows(2 * m + 1);
    for (int j = 0; j < m; ++j) {
      N.row(j) /= fit.values[0][static_cast<std::size_t>(j)];
      N.row(m + j) /= fit.values[1][static_cast<std::size_t>(j)];
    }
    if (N.allFinite()) {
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
  }

  // --- The one-step prediction with the estimates, for figures and residual plots.
  result.t = log.t;
  result.x_measured = log.x;
  result.x_model.resize(K, n);
  result.x_model.row(0) = log.x.row(0);
  std::vector<double> x(static_cast<std::size_t>((K - 1) * n));
  predict_one_step(*sampled, fit.values[0].data(), fit.values[1].data(), fit.values[2][0], x.data());
  for (Eigen::Index k = 1; k < K; ++k)
    for (int i = 0; i < n; ++i) result.x_model(k, i) = x[static_cast<std::size_t>((k - 1) * n + i)];

  // --- Status and message.
  std::string names;
  for (std::size_t i = 0; i < not_identified.size(); ++i) names += (i ? ", " : "") + not_identified[i];
  const double rho = result.residual_lag1_correlation;
  if (!converged) {
    result.status = IdentificationStatus::SolverFailed;
    result.message = fmt::format("the solver stopped ({}): {}", to_string(fit.summary.termination), fit.summary.message);
  } else if (!have_jacobian) {
    result.status = IdentificationStatus::SolverFailed;
    result.message = "the Jacobian could not be evaluated at the solution: no interval";
  } else if (rho > options.max_residual_persistence) {
    result.status = IdentificationStatus::ModelRejected;
    for (ArrayEstimate& a : result.arrays)
      for (ParameterEstimate* p : {&a.theta1, &a.theta2}) p->interval = {};
    result.gust_scale->interval = {};
    result.message = fmt::format(
        "the residuals reject the model: their lag-1 autocorrelation is {:.3f}, above {:g}; a slowly varying error "
        "the model does not explain, which the interval cannot bound: the log does not follow the scenario's plant "
        "(A, B, gust of {}), or its samples are too far apart for v held linear between them (record more often)",
        rho, options.max_residual_persistence, sc.source);
  } else if (!not_identified.empty()) {
    result.status = IdentificationStatus::NotIdentifiable;
    result.message = fmt::format("not identifiable from {}: {} (Jacobian rank {} of {} free parameters, {} null "
                                 "direction{} in theta)",
                                 log.source, names, id.rank, id.free_coordinates, result.null_space.size(),
                                 result.null_space.size() == 1 ? "" : "s");
  } else if (!enough_dof) {
    result.status = IdentificationStatus::NotIdentifiable;
    result.message = fmt::format("too few samples in {} to bound the model error: {} residual degrees of freedom for "
                                 "{} parameters, at least {:g} per parameter are needed ({:g}); record more often or "
                                 "longer",
                                 log.source, result.dof, id.rank, options.min_dof_per_parameter, dof_needed);
  } else {
    result.status = IdentificationStatus::Identified;
    result.message = fmt::format("every fitted parameter identified from {} ({} samples); intervals widened for model "
                                 "error (residual lag-1 autocorrelation {:.3f})",
                                 log.source, K, rho);
  }
  return result;
}

}  // namespace sjacert
