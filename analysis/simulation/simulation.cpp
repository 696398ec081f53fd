#include "analysis/simulation/simulation.hpp"

#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "analysis/simulation/closed_loop.hpp"
#include "analysis/simulation/linear_split.hpp"
#include "analysis/simulation/run_record.hpp"
#include "analysis/simulation/sampled_data.hpp"
#include "model/validation.hpp"
#include "solvers/exponential_integrator.hpp"
#include "solvers/ode.hpp"

namespace sjacert {

using detail::Recorder;
using detail::SummaryAccumulator;
using detail::diverged;


void SimulationOptions::validate() const {
  settings.validate("");
  require_in("", "tail_fraction", tail_fraction, 0.0, 1.0, "must lie in (0, 1]");
}

SimulationResult simulate(const Scenario& sc, const SjaParameters& theta_true,
                          const SimulationOptions& options) {
  options.validate();
  if (sc.controller.sampled()) return simulate_sampled(sc, theta_true, options);
  SimulationResult result;
  result.theta = theta_true;
  result.settings = options.settings;
  // auto is decided once for the scenario (over its θ1 box), and the run reports what it used.
  result.settings.integrator = resolved_integrator(sc, options.settings);
  result.step_stability = RunStepCheck(sc, result.settings)(theta_true);
  ClosedLoop loop(sc, theta_true);
  const int n = loop.n();
  const SimulationSettings& cfg = result.settings;
  const double T = cfg.horizon;

  Eigen::VectorXd y = loop.initial_state();
  Eigen::VectorXd k1(y.size());
  // Both counts are bounded by cfg.max_steps (SimulationSettings::validate), so the casts are safe.
  Recorder recorder(options.recording, record_capacity(cfg), n, loop.m(), result.series);
  SummaryAccumulator acc{T * (1.0 - options.tail_fraction), sc};

  double t = 0.0;
  double next_record = 0.0;
  std::int64_t record_index = 0;
  auto observe = [&](double time) {
    // Record on the grid k·record_interval (a tolerance of a millionth of the interval keeps
    // rounding in t from skipping a sample).
    if (time + 1e-6 * cfg.record_interval >= next_record) {
      recorder.record(time, y, n, loop.signals());
      ++record_index;
      next_record = static_cast<double>(record_index) * cfg.record_interval;
    }
  };
  auto fail = [&](double time) {
    result.status = SimulationStatus::Diverged;
    result.message = fmt::format("diverged at t = {:.6g} s (state non-finite or beyond {:g})", time,
                                 cfg.divergence_bound);
  };

  if (cfg.integrator == Integrator::Rk4 || cfg.integrator == Integrator::Exponential) {
    // The step is shortened, if needed, so that a whole number of steps spans the horizon.
    const auto steps = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(T / cfg.step - 1e-9)));
    const double h = T / static_cast<double>(steps);
    const bool rk4 = cfg.integrator == Integrator::Rk4;
    Rk4Stepper stepper(rk4 ? y.size() : 0);
    Etd2rkStepper exponential(rk4 ? 0 : y.size());
    std::optional<ClosedLoopLinearSplit> split;
    if (!rk4) split.emplace(sc, theta_true, h);
    for (std::int64_t k = 0; k < steps; ++k) {
      t = static_cast<double>(k) * h;
      loop.derivative(t, y, k1);
      observe(t);
      acc.step(t, h, loop.signals());
      if (rk4) {
        stepper.step(loop, t, h, k1, y);
      } else {
        // The guard pattern of the step's start state selects the linear part (linear_split.hpp).
        const PatternSplit& part = split->split(loop.signals().clipped);
        exponential.step(loop, t, part.L, part.step, k1, y);
      }
      ++acc.s.steps;
      if (diverged(y, n, cfg.divergence_bound)) {
        t += h;
        fail(t);
        break;
      }
    }
    if (result.status == SimulationStatus::Completed) t = T;
  } else {
    AdaptiveStepOptions ao;
    ao.abs_tol = cfg.abs_tol;
    ao.rel_tol = cfg.rel_tol;
    ao.min_step = cfg.min_step;
    DormandPrince54Stepper stepper(y.size(), ao);
    double h = cfg.step;
    while (t < T) {
      if (acc.s.steps >= cfg.max_steps) {
        result.status = SimulationStatus::StepBudgetExhausted;
        result.message = fmt::format("stopped at t = {:.6g} s after the step budget simulation.max_steps = {} "
                                     "(raise it, or the step / min_step)",
                                     t, cfg.max_steps);
        break;
      }
      loop.derivative(t, y, k1);
      observe(t);
      // Steps end on the recording grid so that samples are exact, not interpolated.
      const double t_stop = std::min(T, next_record > t ? next_record : T);
      const AdaptiveStepOutcome out = stepper.step(loop, t, h, t_stop, k1, y);
      acc.step(t, out.h_taken, loop.signals());
      ++acc.s.steps;
      acc.s.rejected_steps += out.rejected;
      acc.s.forced_steps += out.forced ? 1 : 0;
      t = (t_stop - (t + out.h_taken) < 1e-12 * T) ? t_stop : t + out.h_taken;
      if (diverged(y, n, cfg.divergence_bound)) {
        fail(t);
        break;
      }
      h = out.h_next;
    }
  }

  // Final sample and final error.
  if (result.status == SimulationStatus::Completed) {
    loop.derivative(t, y, k1);
    next_record = t;  // force the final sample
    observe(t);
  }
  const bool completed = result.status == SimulationStatus::Completed;
  result.summary = acc.finish(completed, completed ? loop.signals().e.norm() : 0.0, t);
  recorder.finish();
  return result;
}

void TimeSeries::allocate(Eigen::Index capacity, int n, int m) {
  t.resize(capacity);
  for (auto* M : {&x, &xm, &e, &f}) M->resize(capacity, n);
  for (auto* M : {&u_d, &u, &v}) M->resize(capacity, m);
  clipped.resize(capacity, m);
}

void TimeSeries::truncate(Eigen::Index rows) {
  t.conservativeResize(rows);
  for (auto* M : {&x, &xm, &e, &u_d, &u, &v, &f}) M->conservativeResize(rows, Eigen::NoChange);
  clipped.conservativeResize(rows, Eigen::NoChange);
}

Eigen::Index record_capacity(const SimulationSettings& s) {
  // Bounded by simulation.max_steps (SimulationSettings::validate), so the cast is safe.
  return static_cast<Eigen::Index>(std::ceil(s.horizon / s.record_interval - 1e-9)) + 2;
}

bool completed_stably(const SimulationResult& r) {
  return r.status == SimulationStatus::Completed && r.step_stability != StepStability::Unstable;
}

bool converged(const SimulationResult& r, const ConvergenceCriterion& criterion) {
  return completed_stably(r) && r.summary.tail_max_error < criterion.tolerance;
}

std::string step_stability_note(const SimulationResult& r) {
  if (r.step_stability != StepStability::Unstable) return "";
  return fmt::format("the RK4 step {:g} s is outside the stability region of the loop's linear part at this theta: "
                     "the numbers are numerical, not the loop's, and the run does not count as converged",
                     rk4_run_step(r.settings));
}

}  // namespace sjacert
