#include "analysis/optimization/gain_cost.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sjacert {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A case whose numbers describe the loop: completed, at a step inside RK4's stability region
/// (a run at an unstable step counts as failed, so that a search is led away from such gains).
bool completed(const MonteCarloCase& c) { return completed_stably(c.simulation); }

/// The quantile over the completed cases of one summary figure, or 1 when it is not a
/// positive finite number.
double scale_of(const MonteCarloResult& r, double q, double (*figure)(const SimulationSummary&), const char* name,
                std::vector<const char*>& defaulted) {
  std::vector<double> v;
  for (const MonteCarloCase& c : r.cases)
    if (completed(c)) v.push_back(figure(c.simulation.summary));
  const double s = v.empty() ? 0.0 : quantile(std::move(v), q);
  if (std::isfinite(s) && s > 0.0) return s;
  defaulted.push_back(name);
  return 1.0;
}

}  // namespace

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double h = static_cast<double>(values.size() - 1) * std::clamp(q, 0.0, 1.0);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const double w = h - static_cast<double>(lo);
  if (w == 0.0 || lo + 1 >= values.size()) return values[lo];
  if (std::isinf(values[lo + 1])) return kInf;
  return values[lo] + w * (values[lo + 1] - values[lo]);
}

double tracking_integral(const SimulationResult& s) {
  if (!completed_stably(s)) return kInf;
  return s.summary.rms_error * s.summary.rms_error * s.summary.end_time;
}

CostScales cost_scales(const MonteCarloResult& start, const OptimizeSettings& o) {
  CostScales s;
  s.tracking = scale_of(
      start, o.quantile,
      [](const SimulationSummary& m) { return m.rms_error * m.rms_error * m.end_time; }, "tracking", s.defaulted);
  s.peak_u = scale_of(start, o.quantile, [](const SimulationSummary& m) { return m.peak_u; }, "peak_u", s.defaulted);
  s.peak_v = scale_of(start, o.quantile, [](const SimulationSummary& m) { return m.peak_v; }, "peak_v", s.defaulted);
  return s;
}

CaseSetCost case_set_cost(const MonteCarloResult& r, const OptimizeSettings& o, const CostScales& scales) {
  CaseSetCost c;
  c.total = r.total;
  c.seed = r.seed;
  c.quantile = o.quantile;
  const double T = r.simulation.horizon;
  const auto n = r.cases.size();
  std::vector<double> tracking(n), effort(n), voltage(n), clipped(n);
  c.integrals.resize(n);
  double worst = -1.0;
  for (std::size_t i = 0; i < n; ++i) {
    const MonteCarloCase& k = r.cases[i];
    const SimulationSummary& m = k.simulation.summary;
    const double J = tracking_integral(k.simulation);
    c.integrals[i] = J;
    // Capped ratios: a single wild case must not dominate beyond the failure cost.
    auto capped = [&](double value, double scale) {
      const double ratio = value / scale;
      return std::isfinite(ratio) ? std::min(ratio, o.failure_cost) : o.failure_cost;
    };
    const double fraction_run = T > 0.0 ? std::clamp(m.end_time / T, 0.0, 1.0) : 1.0;
    if (completed(k)) {
      tracking[i] = capped(J, scales.tracking) + (k.converged ? 0.0 : o.unconverged_cost);
      clipped[i] = T > 0.0 ? m.clipped_time / T : 0.0;
    } else {
      ++c.failed;
      tracking[i] = o.failure_cost * (2.0 - fraction_run);
      clipped[i] = (T > 0.0 ? m.clipped_time / T : 0.0) + (1.0 - fraction_run);
    }
    effort[i] = capped(m.peak_u, scales.peak_u);
    voltage[i] = capped(m.peak_v, scales.peak_v);
    if (k.converged) ++c.converged;
    if (k.simulation.step_stability == StepStability::Unstable) ++c.unstable_step;
    if (std::isfinite(m.peak_u)) c.peak_u = std::max(c.peak_u, m.peak_u);
    if (std::isfinite(m.peak_v)) c.peak_v = std::max(c.peak_v, m.peak_v);
    c.clipped_time = std::max(c.clipped_time, m.clipped_time);
    c.u_limit_use = std::max(c.u_limit_use, m.u_limit_use);
    c.v_limit_use = std::max(c.v_limit_use, m.v_limit_use);
    if (m.u_limit_use > 1.0 || m.v_limit_use > 1.0) ++c.limits_exceeded;
    c.worst_tail_error = std::max(c.worst_tail_error, completed(k) ? m.tail_max_error : kInf);
    const double key = std::isnan(J) ? kInf : J;
    if (key > worst) {
      worst = key;
      c.worst_index = k.index;
    }
  }
  c.worst_tracking_integral = n ? *std::max_element(c.integrals.begin(), c.integrals.end()) : 0.0;
  c.tracking_integral = quantile(c.integrals, o.quantile);
  c.tracking = quantile(tracking, o.quantile);
  c.effort = quantile(effort, o.quantile);
  c.voltage = quantile(voltage, o.quantile);
  c.clipped = quantile(clipped, o.quantile);
  c.cost = o.weight_tracking * c.tracking + o.weight_peak_u * c.effort + o.weight_peak_v * c.voltage +
           o.weight_clipped * c.clipped;
  return c;
}

}  // namespace sjacert
