#include "analysis/region/basin.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <numbers>
#include <tuple>

#include <fmt/format.h>

#include "analysis/simulation/batch_simulation.hpp"
#include "analysis/simulation/step_stability.hpp"
#include "model/validation.hpp"
#include "solvers/parallel_for.hpp"
#include "solvers/random_stream.hpp"

namespace sjacert {

namespace {

/// The smallest s tried below initial_radius before a direction counts as failing at the origin.
constexpr double kOriginFactor = 1e-6;
/// Expansion / contraction factor of the bracket search.
constexpr double kSearchFactor = 4.0;

/// The Monte Carlo criterion: the run completed and max ‖e‖ over the tail is below the tolerance.
bool converged_by(const SimulationStatus status, const SimulationSummary& summary, const ConvergenceCriterion& c) {
  return status == SimulationStatus::Completed && summary.tail_max_error < c.tolerance;
}

}  // namespace

void BasinOptions::validate() const {
  require_at_least("", "directions", directions, 1.0);
  require_in("", "relative_tolerance", relative_tolerance, 0.0, 0.5, "must lie in (0, 0.5]");
  require_positive("", "initial_radius", initial_radius);
  require_finite("", "max_radius", max_radius);
  if (!(max_radius >= initial_radius))
    fail_constraint("", "max_radius", max_radius,
                    fmt::format("must be at least initial_radius = {}", format_value(initial_radius)));
  simulation.validate("");
  criterion.validate("", "");
  require_at_least("", "max_run_steps", static_cast<double>(max_run_steps), 1.0);
  require_at_least("", "stability_safety", stability_safety, 1.0);
  require_at_least("", "max_step_halvings", max_step_halvings, 0.0);
  require_at_least("", "threads", threads, 0.0);
}

BasinOptions basin_options(const RunSettings& run) {
  return basin_options(run.region, run.simulation, run.montecarlo.criterion);
}

BasinOptions basin_options(const RegionSettings& region, const SimulationSettings& simulation,
                           const ConvergenceCriterion& criterion) {
  BasinOptions o;
  o.directions = region.directions;
  o.seed = region.seed;
  o.relative_tolerance = region.relative_tolerance;
  o.initial_radius = region.initial_radius;
  o.max_radius = region.max_radius;
  o.max_run_steps = region.max_run_steps;
  o.simulation = simulation;
  o.criterion = criterion;
  return o;
}

StableStep stable_rk4_step(const Scenario& s, const SjaParameters& theta, double configured_step, double safety) {
  // The unclipped loop's linear part at this θ* (analysis/simulation/step_stability.hpp).
  const Eigen::VectorXd lambda = theta.theta1.cwiseQuotient(s.theta_hat.theta1);
  const Eigen::VectorXcd eig = closed_loop_eigenvalues(s, lambda);
  StableStep out;
  out.spectral_radius = eig.cwiseAbs().maxCoeff();
  out.step = configured_step;
  auto stable = [&](double h) {
    for (Eigen::Index i = 0; i < eig.size(); ++i)
      if (eig(i).real() < 0.0 && rk4_amplification(safety * h * eig(i)) > 1.0) return false;
    return true;
  };
  while (!stable(out.step) && out.halvings < 40) {
    out.step *= 0.5;
    ++out.halvings;
  }
  return out;
}

Eigen::MatrixXd basin_directions(int n, int count, std::uint64_t seed) {
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n, count);
  for (int k = 0; k < count; ++k) {
    if (k < 2 * n) {
      D(k / 2, k) = k % 2 == 0 ? 1.0 : -1.0;
      continue;
    }
    RandomStream stream(seed, static_cast<std::uint64_t>(k));
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; i += 2) {
      // Box–Muller; 1 − u ∈ (0, 1] keeps the logarithm finite.
      const double r = std::sqrt(-2.0 * std::log(1.0 - stream.uniform01()));
      const double a = 2.0 * std::numbers::pi * stream.uniform01();
      v(i) = r * std::cos(a);
      if (i + 1 < n) v(i + 1) = r * std::sin(a);
    }
    const double norm = v.norm();
    if (norm > 0.0) D.col(k) = v / norm;
    else D(0, k) = 1.0;
  }
  return D;
}

Scenario with_initial_error(const Scenario& scenario, const Eigen::VectorXd& e0) {
  Scenario s = scenario;
  s.x0 = scenario.xm0 + e0;
  return s;
}

StableStep basin_step(const Scenario& s, const SjaParameters& theta, const BasinOptions& o) {
  const Integrator configured = o.simulation.integrator;
  if (configured == Integrator::DormandPrince54) return StableStep{o.simulation.step, 0.0, 0, configured};
  const StableStep rk4 = stable_rk4_step(s, theta, o.simulation.step, o.stability_safety);
  const StableStep exponential{o.simulation.step, rk4.spectral_radius, 0, Integrator::Exponential};
  switch (configured) {
    case Integrator::Exponential: return exponential;
    case Integrator::Auto: return rk4.halvings == 0 ? rk4 : exponential;
    default:  // Rk4: kept wherever its stable step fits the run budget
      return run_steps(o.simulation, rk4.step) <= o.max_run_steps ? rk4 : exponential;
  }
}

bool basin_affordable(const StableStep& step, const BasinOptions& o) {
  return step.method == Integrator::DormandPrince54 || run_steps(o.simulation, step.step) <= o.max_run_steps;
}

BasinRun simulate_initial_error(const Scenario& scenario, const SjaParameters& theta, const Eigen::VectorXd& e0,
                                const BasinOptions& o, double step, std::optional<Integrator> method) {
  SimulationOptions so;
  so.settings = o.simulation;
  if (method) so.settings.integrator = *method;
  if (so.settings.integrator != Integrator::DormandPrince54) so.settings.step = step;
  so.recording = SeriesRecording::Off;
  so.tail_fraction = o.criterion.tail_fraction;
  BasinRun run;
  run.simulation = simulate(with_initial_error(scenario, e0), theta, so);
  run.converged = converged_by(run.simulation.status, run.simulation.summary, o.criterion);
  return run;
}

namespace {

/// The search along one direction (the file comment of basin.hpp) as a sequence of runs: the
/// search names the next run it needs (radius() along its direction with step()), is told
/// whether that run converged (report()), and so on until done().  The scalar and the batched
/// drivers below feed it the same outcomes, so they find the same result.
class DirectionSearch final : public RaySearch {
 public:
  DirectionSearch(const Eigen::VectorXd& direction, const BasinOptions& o, double step, Integrator method)
      : o_(o), fixed_step_(method != Integrator::DormandPrince54), h_(step) {
    out_.direction = direction;
    begin_attempt();
  }

  bool done() const override { return phase_ == Phase::Done; }
  double radius() const override { return s_run_; }  ///< the next run starts at e(0) = radius()·d...
  double step() const override { return h_run_; }    ///< ...and is integrated with this step
  const Eigen::VectorXd& direction() const { return out_.direction; }

  void report(SimulationStatus status, const SimulationSummary& summary) override {
    report(converged_by(status, summary, o_.criterion));
  }

  void report(bool converged) {
    ++out_.simulations;
    switch (phase_) {
      case Phase::First:  // s = initial_radius
      case Phase::Expand:
      case Phase::Shrink:
        // The bracket search: a converging s is the new lower end, a failing one the upper.
        // Growing goes on while s converges and shrinking while it fails; the first change of
        // outcome closes the bracket, which is then bisected.
        (converged ? lo_ : hi_) = s_;
        if (converged) phase_ == Phase::Shrink ? bisect() : expand();
        else phase_ == Phase::Expand ? bisect() : shrink();
        break;
      case Phase::Bisect:
        (converged ? lo_ : hi_) = s_run_;
        bisect();
        break;
      case Phase::Confirm:
        // A failure caused by the step is not a basin boundary: the failing end converged with
        // half the step, so search again with that step.
        if (converged) {
          h_ *= 0.5;
          ++attempt_;
          begin_attempt();
        } else {
          out_.confirmed = true;
          phase_ = Phase::Done;
        }
        break;
      case Phase::Done: break;
    }
  }

  BasinDirection take() { return std::move(out_); }

 private:
  enum class Phase { First, Expand, Shrink, Bisect, Confirm, Done };

  void run(Phase p, double s, double h) {
    phase_ = p;
    s_run_ = s;
    h_run_ = h;
  }
  void begin_attempt() {
    lo_ = 0.0;
    hi_ = std::numeric_limits<double>::infinity();
    out_.status = BasinDirectionStatus::Bracketed;
    s_ = o_.initial_radius;
    run(Phase::First, s_, h_);
  }
  // s was found to converge: multiply by 4 up to max_radius.
  void expand() {
    if (s_ >= o_.max_radius) {
      out_.status = BasinDirectionStatus::BeyondLimit;
      return finish_attempt();
    }
    s_ = std::min(kSearchFactor * s_, o_.max_radius);
    run(Phase::Expand, s_, h_);
  }
  // s was found to fail: divide by 4 down to initial_radius·kOriginFactor.
  void shrink() {
    s_ /= kSearchFactor;
    if (s_ < o_.initial_radius * kOriginFactor) {
      out_.status = BasinDirectionStatus::FailsNearOrigin;
      return finish_attempt();
    }
    run(Phase::Shrink, s_, h_);
  }
  // Geometric bisection of [lo, hi] to the relative tolerance (or adjacent doubles).
  void bisect() {
    if (hi_ - lo_ > o_.relative_tolerance * hi_) {
      const double mid = std::sqrt(lo_ * hi_);
      if (mid > lo_ && mid < hi_) return run(Phase::Bisect, mid, h_);
    }
    finish_attempt();
  }
  // The bracket of this attempt; then re-run the failing end with half the step (RK4).
  void finish_attempt() {
    out_.radius = lo_;
    out_.failing = hi_;
    out_.step = fixed_step_ ? h_ : o_.simulation.step;
    out_.step_halvings = attempt_;
    out_.confirmed = false;
    if (!fixed_step_ || std::isinf(hi_)) {
      phase_ = Phase::Done;
      return;
    }
    const bool may_halve = attempt_ < o_.max_step_halvings && run_steps(o_.simulation, 0.5 * h_) <= o_.max_run_steps;
    if (may_halve) return run(Phase::Confirm, hi_, 0.5 * h_);
    phase_ = Phase::Done;
  }

  const BasinOptions& o_;
  bool fixed_step_;  // RK4 or exponential: the failing end is confirmed with half the step
  double h_;
  int attempt_ = 0;
  double lo_ = 0.0, hi_ = 0.0, s_ = 0.0;  // the bracket and the expanding / shrinking radius
  Phase phase_ = Phase::First;
  double s_run_ = 0.0, h_run_ = 0.0;      // the run asked for
  BasinDirection out_;
};

}  // namespace

BasinDirection search_direction(const Scenario& scenario, const SjaParameters& theta, const Eigen::VectorXd& d,
                                const BasinOptions& o, double step, std::optional<Integrator> method) {
  const Integrator m = method.value_or(o.simulation.integrator);
  DirectionSearch search(d, o, step, m);
  while (!search.done())
    search.report(simulate_initial_error(scenario, theta, search.radius() * d, o, search.step(), m).converged);
  return search.take();
}

void advance_on_batched_kernel(std::span<RaySearch* const> searches, std::span<const DirectionTask> tasks,
                               const BasinOptions& o, const std::function<void(std::int64_t)>& after_round) {
  auto method_of = [&](const DirectionTask& t) { return t.method.value_or(o.simulation.integrator); };
  // Rounds: every unfinished search asks for one run; the runs of one (scenario, step, method)
  // form one batch.  A simulator (its closed loop, input table and, for the exponential
  // integrator, its step matrices) is built once per triple.
  using Key = std::tuple<const Scenario*, double, Integrator>;
  std::map<Key, BatchSimulator> simulators;
  auto simulator = [&](const Key& key) -> const BatchSimulator& {
    auto it = simulators.find(key);
    if (it != simulators.end()) return it->second;
    BatchSimulationOptions bo;
    bo.simulation = o.simulation;
    bo.simulation.integrator = std::get<2>(key);
    bo.simulation.step = std::get<1>(key);
    bo.tail_fraction = o.criterion.tail_fraction;
    bo.threads = o.threads;
    return simulators.try_emplace(key, *std::get<0>(key), bo).first->second;
  };
  while (true) {
    std::map<Key, std::vector<std::size_t>> batches;
    for (std::size_t k = 0; k < searches.size(); ++k)
      if (!searches[k]->done()) batches[{tasks[k].scenario, searches[k]->step(), method_of(tasks[k])}].push_back(k);
    if (batches.empty()) break;
    for (const auto& [key, members] : batches) {
      std::vector<SjaParameters> thetas;
      std::vector<Eigen::VectorXd> x0;
      thetas.reserve(members.size());
      x0.reserve(members.size());
      for (std::size_t k : members) {
        thetas.push_back(*tasks[k].theta);
        // x(0) = x_m(0) + s·d, as with_initial_error forms it.
        x0.push_back(std::get<0>(key)->xm0 + searches[k]->radius() * tasks[k].direction);
      }
      const BatchSimulationResult r = simulator(key).run(thetas, x0);
      for (std::size_t i = 0; i < members.size(); ++i) searches[members[i]]->report(r.cases[i].status, r.cases[i].summary);
    }
    std::int64_t done = 0;
    for (RaySearch* s : searches) done += s->done() ? 1 : 0;
    if (after_round) after_round(done);
  }
}

std::vector<BasinDirection> search_directions(std::span<const DirectionTask> tasks, const BasinOptions& o) {
  std::vector<BasinDirection> out(tasks.size());
  const auto total = static_cast<std::int64_t>(tasks.size());
  auto method_of = [&](const DirectionTask& t) { return t.method.value_or(o.simulation.integrator); };
  // RK4 searches go to the batched kernel (when batched), every other one to simulate(), one
  // direction per worker.
  std::vector<std::size_t> scalar, batched;
  for (std::size_t k = 0; k < tasks.size(); ++k)
    (o.batched && runs_on_batched_kernel(*tasks[k].scenario, method_of(tasks[k])) ? batched : scalar).push_back(k);
  std::int64_t finished = 0;
  if (!scalar.empty()) {
    ParallelForOptions po;
    po.threads = o.threads;
    if (o.progress) po.progress = [&](std::int64_t done, std::int64_t) { o.progress(done, total); };
    parallel_for(
        static_cast<std::int64_t>(scalar.size()),
        [&](std::int64_t i, int) {
          const std::size_t k = scalar[static_cast<std::size_t>(i)];
          const DirectionTask& t = tasks[k];
          out[k] = search_direction(*t.scenario, *t.theta, t.direction, o, t.step, method_of(t));
        },
        po);
    finished = static_cast<std::int64_t>(scalar.size());
  }
  if (batched.empty()) return out;

  std::vector<DirectionSearch> searches;
  searches.reserve(batched.size());
  std::vector<DirectionTask> batched_tasks;
  std::vector<RaySearch*> rays;
  for (std::size_t k : batched) {
    searches.emplace_back(tasks[k].direction, o, tasks[k].step, method_of(tasks[k]));
    batched_tasks.push_back(tasks[k]);
  }
  for (DirectionSearch& s : searches) rays.push_back(&s);
  const std::int64_t scalar_done = finished;
  advance_on_batched_kernel(rays, batched_tasks, o, [&](std::int64_t done) {
    if (o.progress && scalar_done + done != finished) o.progress(scalar_done + done, total);
    finished = scalar_done + done;
  });
  for (std::size_t k = 0; k < searches.size(); ++k) out[batched[k]] = searches[k].take();
  return out;
}

std::int64_t run_steps(const SimulationSettings& simulation, double step) {
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(simulation.horizon / step - 1e-9)));
}

BasinResult skipped_basin(const SjaParameters& theta, const StableStep& step, const BasinOptions& o) {
  BasinResult r;
  r.status = BasinStatus::NotSimulated;
  r.theta = theta;
  r.step = step;
  r.seed = o.seed;
  r.relative_tolerance = o.relative_tolerance;
  r.max_radius = o.max_radius;
  r.min_radius = std::numeric_limits<double>::quiet_NaN();
  if (step.method == Integrator::Exponential)
    r.message = fmt::format(
        "not simulated: even the exponential integrator at the configured step {:.3g} s needs {} steps per run, more "
        "than region.max_run_steps = {}",
        step.step, run_steps(o.simulation, step.step), o.max_run_steps);
  else
    r.message = fmt::format(
        "not simulated: the stable RK4 step {:.3g} s (spectral radius {:.4g} 1/s) needs {} steps per run, more than "
        "region.max_run_steps = {}",
        step.step, step.spectral_radius, run_steps(o.simulation, step.step), o.max_run_steps);
  return r;
}

BasinResult summarize_basin(const SjaParameters& theta, std::vector<BasinDirection> directions, const StableStep& step,
                            const BasinOptions& o) {
  BasinResult r;
  r.theta = theta;
  r.directions = std::move(directions);
  r.step = step;
  r.seed = o.seed;
  r.relative_tolerance = o.relative_tolerance;
  r.max_radius = o.max_radius;
  r.min_radius = std::numeric_limits<double>::infinity();
  bool all_beyond = !r.directions.empty();
  for (std::size_t k = 0; k < r.directions.size(); ++k) {
    const BasinDirection& d = r.directions[k];
    r.simulations += d.simulations;
    if (step.method != Integrator::DormandPrince54 && std::isfinite(d.failing) && !d.confirmed) ++r.unconfirmed;
    if (d.status == BasinDirectionStatus::FailsNearOrigin) r.status = BasinStatus::OriginFails;
    all_beyond = all_beyond && d.status == BasinDirectionStatus::BeyondLimit;
    if (d.radius < r.min_radius) {
      r.min_radius = d.radius;
      r.min_direction = static_cast<int>(k);
    }
  }
  r.min_beyond_limit = all_beyond;
  if (r.directions.empty()) r.min_radius = 0.0;
  if (r.status == BasinStatus::OriginFails)
    r.message = fmt::format("the loop does not converge near e(0) = 0 along direction {} (sampled)", r.min_direction);
  else if (all_beyond)
    r.message = fmt::format("every one of {} directions converges up to the search limit {:g} (sampled)",
                            r.directions.size(), o.max_radius);
  else
    r.message = fmt::format("smallest radius {:.4g} along direction {} of {} (bisected to relative {:g}; sampled)",
                            r.min_radius, r.min_direction, r.directions.size(), o.relative_tolerance);
  if (r.unconfirmed > 0)
    r.message += fmt::format("; {} failing end(s) not confirmed with half the step (budget region.max_run_steps): "
                             "those boundaries may be the step's",
                             r.unconfirmed);
  return r;
}

BasinResult simulated_basin(const Scenario& scenario, const SjaParameters& theta, const BasinOptions& o) {
  o.validate();
  const StableStep step = basin_step(scenario, theta, o);
  if (!basin_affordable(step, o)) return skipped_basin(theta, step, o);
  const Eigen::MatrixXd D = basin_directions(scenario.n(), o.directions, o.seed);
  std::vector<DirectionTask> tasks(static_cast<std::size_t>(o.directions));
  for (int k = 0; k < o.directions; ++k)
    tasks[static_cast<std::size_t>(k)] = {&scenario, &theta, D.col(k), step.step, step.method};
  std::vector<BasinDirection> dirs = search_directions(tasks, o);
  return summarize_basin(theta, std::move(dirs), step, o);
}

}  // namespace sjacert
