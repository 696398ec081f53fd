#include "analysis/region/guard_clip.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include <fmt/format.h>

#include "analysis/simulation/batch_simulation.hpp"
#include "solvers/parallel_for.hpp"

namespace sjacert {

namespace {

/// The bracket search's factors, those of the basin search (basin.cpp).
constexpr double kOriginFactor = 1e-6;
constexpr double kSearchFactor = 4.0;

/// The search of guard_clip.hpp as a sequence of runs (RaySearch): the scalar and the batched
/// drivers feed it the same outcomes, so they find the same result.
class GuardClipSearch final : public RaySearch {
 public:
  GuardClipSearch(const BasinOptions& o, double step) : o_(o), h_(step), s_(o.initial_radius) {}

  bool done() const override { return phase_ == Phase::Done; }
  double radius() const override { return s_; }
  double step() const override { return h_; }
  void report(SimulationStatus, const SimulationSummary& summary) override { report(summary.clipped_time > 0.0); }

  void report(bool clips) {
    ++out_.simulations;
    if (phase_ == Phase::Done) return;
    // A clipping s is the new upper end, another the new lower one.  Before the bracket closes,
    // s is divided while it clips and multiplied while it does not; the first change of outcome
    // closes the bracket, which is then bisected.
    (clips ? hi_ : lo_) = s_;
    if (phase_ == Phase::Bisect) return bisect();
    if (clips) phase_ == Phase::Expand ? bisect() : shrink();
    else phase_ == Phase::Shrink ? bisect() : expand();
  }

  /// The run from e(0) = 0 made before the search (it counts in the simulations).
  int origin_runs = 0;
  GuardClipDirection take() const {
    GuardClipDirection out = out_;
    out.simulations += origin_runs;
    return out;
  }

 private:
  enum class Phase { First, Shrink, Expand, Bisect, Done };

  void shrink() {
    s_ /= kSearchFactor;
    if (s_ < o_.initial_radius * kOriginFactor) {  // clipping at once
      out_.radius = 0.0;
      out_.below = 0.0;
      phase_ = Phase::Done;
      return;
    }
    phase_ = Phase::Shrink;
  }
  void expand() {
    if (s_ >= o_.max_radius) {  // radius +∞: no clipping up to the search limit
      out_.below = lo_;
      phase_ = Phase::Done;
      return;
    }
    s_ = std::min(kSearchFactor * s_, o_.max_radius);
    phase_ = Phase::Expand;
  }
  void bisect() {
    if (hi_ - lo_ > o_.relative_tolerance * hi_) {
      const double mid = std::sqrt(lo_ * hi_);
      if (mid > lo_ && mid < hi_) {
        s_ = mid;
        phase_ = Phase::Bisect;
        return;
      }
    }
    out_.radius = hi_;
    out_.below = lo_;
    phase_ = Phase::Done;
  }

  const BasinOptions& o_;
  double h_;
  double s_;
  double lo_ = 0.0, hi_ = std::numeric_limits<double>::infinity();
  Phase phase_ = Phase::First;
  GuardClipDirection out_;
};

/// The search's answer when the run from e(0) = 0 clips: s = 0 clips, so it is the smallest.
GuardClipDirection clipping_at_origin() {
  GuardClipDirection out;
  out.radius = 0.0;
  out.below = 0.0;
  out.simulations = 1;
  out.at_origin = true;
  return out;
}

/// The one run from e(0) = 0 of a (scenario, θ*, step, method), as a search for the batched driver.
class OriginRun final : public RaySearch {
 public:
  explicit OriginRun(double step) : h_(step) {}
  bool done() const override { return done_; }
  double radius() const override { return 0.0; }
  double step() const override { return h_; }
  void report(SimulationStatus, const SimulationSummary& summary) override {
    clips = summary.clipped_time > 0.0;
    done_ = true;
  }
  bool clips = false;

 private:
  double h_;
  bool done_ = false;
};

}  // namespace

GuardClipDirection search_guard_clip(const Scenario& scenario, const SjaParameters& theta, const Eigen::VectorXd& d,
                                     const BasinOptions& o, const StableStep& step) {
  const BasinRun origin =
      simulate_initial_error(scenario, theta, Eigen::VectorXd::Zero(d.size()), o, step.step, step.method);
  if (origin.simulation.summary.clipped_time > 0.0) return clipping_at_origin();
  GuardClipSearch search(o, step.step);
  ++search.origin_runs;
  while (!search.done()) {
    const BasinRun run = simulate_initial_error(scenario, theta, search.radius() * d, o, step.step, step.method);
    search.report(run.simulation.status, run.simulation.summary);
  }
  return search.take();
}

namespace {

/// Runs every search to its end along its task: on the batched kernel where the task's method
/// runs there (options.batched), the searches advancing together, else one by one in parallel;
/// the same runs either way.
void run_searches(std::span<RaySearch* const> searches, std::span<const DirectionTask> tasks, const BasinOptions& o) {
  auto method_of = [&](const DirectionTask& t) { return t.method.value_or(o.simulation.integrator); };
  std::vector<std::size_t> scalar;
  std::vector<RaySearch*> rays;
  std::vector<DirectionTask> kernel_tasks;
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    if (o.batched && runs_on_batched_kernel(*tasks[k].scenario, method_of(tasks[k]))) {
      rays.push_back(searches[k]);
      kernel_tasks.push_back(tasks[k]);
    } else {
      scalar.push_back(k);
    }
  }
  ParallelForOptions po;
  po.threads = o.threads;
  parallel_for(
      static_cast<std::int64_t>(scalar.size()),
      [&](std::int64_t i, int) {
        const std::size_t k = scalar[static_cast<std::size_t>(i)];
        const DirectionTask& t = tasks[k];
        RaySearch& search = *searches[k];
        while (!search.done()) {
          const BasinRun run =
              simulate_initial_error(*t.scenario, *t.theta, search.radius() * t.direction, o, search.step(), method_of(t));
          search.report(run.simulation.status, run.simulation.summary);
        }
      },
      po);
  if (!rays.empty()) advance_on_batched_kernel(rays, kernel_tasks, o, {});
}

}  // namespace

std::vector<GuardClipDirection> search_guard_clips(std::span<const DirectionTask> tasks, const BasinOptions& o) {
  std::vector<GuardClipDirection> out(tasks.size());
  auto method_of = [&](const DirectionTask& t) { return t.method.value_or(o.simulation.integrator); };
  // The run from e(0) = 0, once per distinct (scenario, θ*, step, method): the same run as the
  // first one search_guard_clip makes along each of their directions.
  using Key = std::tuple<const Scenario*, const SjaParameters*, double, Integrator>;
  auto key_of = [&](const DirectionTask& t) { return Key{t.scenario, t.theta, t.step, method_of(t)}; };
  std::map<Key, std::size_t> origin_of;  // key -> index into origin_tasks
  std::vector<DirectionTask> origin_tasks;
  for (const DirectionTask& t : tasks)
    if (origin_of.try_emplace(key_of(t), origin_tasks.size()).second) origin_tasks.push_back(t);
  std::vector<OriginRun> origins;
  origins.reserve(origin_tasks.size());
  std::vector<RaySearch*> origin_searches;
  for (const DirectionTask& t : origin_tasks) {
    origins.emplace_back(t.step);
    origin_searches.push_back(&origins.back());
  }
  run_searches(origin_searches, origin_tasks, o);

  // The searches, where the run from the origin does not clip.
  std::vector<std::size_t> searched;
  std::vector<GuardClipSearch> searches;
  std::vector<DirectionTask> searched_tasks;
  searches.reserve(tasks.size());
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    if (origins[origin_of.at(key_of(tasks[k]))].clips) {
      out[k] = clipping_at_origin();
      continue;
    }
    searched.push_back(k);
    searches.emplace_back(o, tasks[k].step);
    searches.back().origin_runs = 1;
    searched_tasks.push_back(tasks[k]);
  }
  std::vector<RaySearch*> rays;
  for (GuardClipSearch& s : searches) rays.push_back(&s);
  run_searches(rays, searched_tasks, o);
  for (std::size_t i = 0; i < searched.size(); ++i) out[searched[i]] = searches[i].take();
  return out;
}

GuardClipResult summarize_guard_clip(std::vector<GuardClipDirection> directions, const BasinOptions& o) {
  GuardClipResult r;
  r.directions = std::move(directions);
  for (std::size_t k = 0; k < r.directions.size(); ++k)
    if (r.directions[k].radius < r.min_radius) {
      r.min_radius = r.directions[k].radius;
      r.min_direction = static_cast<int>(k);
    }
  const bool at_origin = !r.directions.empty() && std::all_of(r.directions.begin(), r.directions.end(),
                                                               [](const GuardClipDirection& d) { return d.at_origin; });
  if (at_origin)
    r.message = "the guard clips already in the run from e(0) = 0 (the reference and the gust alone drive it), so at "
                "||e(0)|| = 0 along every direction (sampled)";
  else if (std::isinf(r.min_radius))
    r.message = fmt::format("the guard does not clip up to the search limit {:g} along any of {} directions (sampled)",
                            o.max_radius, r.directions.size());
  else
    r.message = fmt::format("the guard first clips at ||e(0)|| = {:.4g} along direction {} of {} (bisected to "
                            "relative {:g}; sampled)",
                            r.min_radius, r.min_direction, r.directions.size(), o.relative_tolerance);
  return r;
}

}  // namespace sjacert
