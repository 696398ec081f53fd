#include "analysis/region/guard_clip.hpp"

#include <algorithm>
#include <cmath>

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

  GuardClipDirection take() const { return out_; }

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

}  // namespace

GuardClipDirection search_guard_clip(const Scenario& scenario, const SjaParameters& theta, const Eigen::VectorXd& d,
                                     const BasinOptions& o, const StableStep& step) {
  GuardClipSearch search(o, step.step);
  while (!search.done()) {
    const BasinRun run = simulate_initial_error(scenario, theta, search.radius() * d, o, step.step, step.method);
    search.report(run.simulation.status, run.simulation.summary);
  }
  return search.take();
}

std::vector<GuardClipDirection> search_guard_clips(std::span<const DirectionTask> tasks, const BasinOptions& o) {
  std::vector<GuardClipDirection> out(tasks.size());
  auto method_of = [&](const DirectionTask& t) { return t.method.value_or(o.simulation.integrator); };
  std::vector<std::size_t> scalar, batched;
  for (std::size_t k = 0; k < tasks.size(); ++k)
    (o.batched && runs_on_batched_kernel(*tasks[k].scenario, method_of(tasks[k])) ? batched : scalar).push_back(k);
  ParallelForOptions po;
  po.threads = o.threads;
  parallel_for(
      static_cast<std::int64_t>(scalar.size()),
      [&](std::int64_t i, int) {
        const DirectionTask& t = tasks[scalar[static_cast<std::size_t>(i)]];
        out[scalar[static_cast<std::size_t>(i)]] =
            search_guard_clip(*t.scenario, *t.theta, t.direction, o, {t.step, 0.0, 0, method_of(t)});
      },
      po);
  std::vector<GuardClipSearch> searches;
  std::vector<DirectionTask> batched_tasks;
  std::vector<RaySearch*> rays;
  searches.reserve(batched.size());
  for (std::size_t k : batched) {
    searches.emplace_back(o, tasks[k].step);
    batched_tasks.push_back(tasks[k]);
  }
  for (GuardClipSearch& s : searches) rays.push_back(&s);
  if (!rays.empty()) advance_on_batched_kernel(rays, batched_tasks, o, {});
  for (std::size_t k = 0; k < batched.size(); ++k) out[batched[k]] = searches[k].take();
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
  if (std::isinf(r.min_radius))
    r.message = fmt::format("the guard does not clip up to the search limit {:g} along any of {} directions (sampled)",
                            o.max_radius, r.directions.size());
  else
    r.message = fmt::format("the guard first clips at ||e(0)|| = {:.4g} along direction {} of {} (bisected to "
                            "relative {:g}; sampled)",
                            r.min_radius, r.min_direction, r.directions.size(), o.relative_tolerance);
  return r;
}

}  // namespace sjacert
