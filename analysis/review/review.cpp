#include "analysis/review/review.hpp"

#include <algorithm>
#include <cmath>
#include <future>
#include <mutex>
#include <limits>

#include <fmt/format.h>

#include "analysis/certificate/parameter_point.hpp"
#include "model/input_error.hpp"
#include "model/validation.hpp"
#include "solvers/distributed.hpp"
#include "solvers/parallel_for.hpp"

namespace sjacert {

namespace {


using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

/// Progress over stages of known relative cost, which may run side by side: the time left is the
/// remaining planned cost at the speed observed so far.  Thread-safe; the sink is called under
/// its lock, so never concurrently.
class StageClock {
 public:
  StageClock(std::vector<std::pair<ReviewStage, double>> stages, std::function<void(const ReviewProgress&)> sink)
      : stages_(std::move(stages)), fraction_(stages_.size(), 0.0), sink_(std::move(sink)), start_(Clock::now()) {
    for (const auto& [stage, weight] : stages_) total_ += weight;
  }

  void begin(ReviewStage stage) { report(stage, 0.0); }
  /// `fraction` of `stage` is done (never less than before).
  void report(ReviewStage stage, double fraction) {
    const std::lock_guard<std::mutex> lock(mutex_);
    const std::size_t i = index_of(stage);
    if (i >= stages_.size()) return;
    fraction_[i] = std::max(fraction_[i], std::clamp(fraction, 0.0, 1.0));
    if (!sink_) return;
    double done = 0.0;
    for (std::size_t k = 0; k < stages_.size(); ++k) done += fraction_[k] * stages_[k].second;
    ReviewProgress p;
    p.stage = stage;
    p.stage_index = static_cast<int>(i);
    p.stages = static_cast<int>(stages_.size());
    p.stage_fraction = fraction_[i];
    p.fraction = total_ > 0.0 ? done / total_ : 1.0;
    p.elapsed = seconds_since(start_);
    p.seconds_left = done > 0.0 ? p.elapsed * (total_ - done) / done : 0.0;
    sink_(p);
  }
  void end(ReviewStage stage) { report(stage, 1.0); }
  double elapsed() const { return seconds_since(start_); }

 private:
  std::size_t index_of(ReviewStage stage) const {
    std::size_t i = 0;
    while (i < stages_.size() && stages_[i].first != stage) ++i;
    return i;
  }

  std::vector<std::pair<ReviewStage, double>> stages_;
  std::vector<double> fraction_;
  std::function<void(const ReviewProgress&)> sink_;
  Clock::time_point start_;
  double total_ = 0.0;
  std::mutex mutex_;
};

}  // namespace

bool review_stage_available(ReviewStage) { return true; }

ReviewPlan review_plan(const Configuration& c, ReviewDepth depth) {
  ReviewPlan p;
  p.depth = depth;
  const bool quick = depth == ReviewDepth::Quick;
  // Box and p*: the options of `sjacert certify` (its box budget for both).
  p.box.max_boxes = p.p_star.max_boxes;
  // Envelope: the sweep of `sjacert envelope`, with simulations per level.
  p.envelope.run = c.run;
  p.envelope.simulate = true;
  p.envelope.simulation_cases = quick ? 5 : 20;
  if (quick) {
    p.envelope.steps = 6;
    p.envelope.samples = 5000;
  }
  p.envelope.p_star.max_deviation = std::max(p.envelope.p_star.max_deviation, p.envelope.max_deviation);
  // Design: `sjacert design` (orderings and allocation, validated); quick: a short search.
  p.design.run = c.run;
  if (quick) {
    p.design.optimizer.global_max_evaluations = 80;
    p.design.optimizer.local_max_evaluations = 40;
    p.design.validation_cases = 10;
  }
  // Monte Carlo: the configured study, with at least 1000 cases for the full review.
  p.monte_carlo = monte_carlo_options(c.run);
  p.monte_carlo.recording = SeriesRecording::Record;
  if (!quick) p.monte_carlo.settings.cases = std::max<std::int64_t>(p.monte_carlo.settings.cases, 1000);
  // Region: `sjacert region` with the [region] settings (c = 1 first: the configured gains);
  // quick: c = 1 and the first directions only.
  p.region = region_sweep_options(c.run);
  if (quick) {
    p.region.scale_min = p.region.scale_max = 1.0;
    p.region.scale_steps = 1;
    p.region.settings.directions = std::min(p.region.settings.directions, kQuickRegionDirections);
  }
  // Optimization: `sjacert optimize` (quick: a few evaluations on a few cases).
  p.optimization = gain_optimization_options(c.run);
  if (quick) {
    p.optimization.budget = kQuickOptimizationBudget;
    p.optimization.problem.train_cases = std::min(p.optimization.problem.train_cases, kQuickTrainCases);
    p.optimization.problem.validate_cases = std::min(p.optimization.problem.validate_cases, kQuickValidateCases);
  }
  // Robustness: `sjacert falsify` with the measure of the Monte Carlo criterion (the tail error)
  // and its other defaults, and `sjacert margins` (quick: a coarser frequency grid).
  p.falsification = falsify_options(c.run);
  p.falsification.measure = FalsifyMeasure::TailError;
  p.falsification.budget = quick ? kQuickFalsifyBudget : kFullFalsifyBudget;
  if (quick) p.margins.frequencies = kQuickMarginFrequencies;
  // The flight computer: `sjacert robustness` on the configured Monte Carlo settings.
  p.sampled_data.monte_carlo = monte_carlo_options(c.run);
  if (quick) {
    p.sampled_data.cases = kQuickSampledCases;
    p.sampled_data.bisections = kQuickSampledBisections;
  }
  return p;
}

std::vector<std::pair<ReviewStage, double>> review_stage_weights(const ReviewPlan& p) {
  // Rough cost in seconds on one core of the development machine (README "Speed": a 10 s
  // bantam simulation, 10^4 RK4 steps, takes 3 ms, so about 3e-7 s per step).
  const SimulationSettings& sim = p.monte_carlo.simulation;
  const double per_simulation = 3e-7 * sim.horizon / std::max(sim.step, 1e-6);
  const double levels = p.envelope.steps + 1.0;
  return {{ReviewStage::Point, 0.2},
          {ReviewStage::StepCheck, 0.02},
          {ReviewStage::Box, 0.5},
          {ReviewStage::Envelope, levels * (static_cast<double>(p.envelope.samples) * 2e-6 +
                                            p.envelope.simulation_cases * per_simulation) + 0.3},
          {ReviewStage::Design, (p.design.optimizer.global_max_evaluations + p.design.optimizer.local_max_evaluations) * 1.5e-3 +
                                    p.design.validation_cases * per_simulation + 0.3},
          {ReviewStage::MonteCarlo, static_cast<double>(p.monte_carlo.settings.cases) * per_simulation},
          // Box points (certificates), then about 15 bisection runs per direction at theta_hat
          // and at the box's worst point for each simulated scale (for bantam the scales above
          // c ~ 10^3 are too stiff to simulate, and stop at the certificates).
          {ReviewStage::Region, static_cast<double>(p.region.settings.box_samples) * 2e-4 +
                                    std::min(p.region.scale_steps, 7) * 2.0 * p.region.settings.directions * 15.0 *
                                        per_simulation},
          // Every evaluation simulates the training set, the validation both tunings, on the
          // batched kernel (README "Speed": about 1/16 of a recorded scalar run per case).
          {ReviewStage::Optimization,
           (static_cast<double>(p.optimization.budget) * static_cast<double>(p.optimization.problem.train_cases) +
            2.0 * static_cast<double>(p.optimization.problem.validate_cases)) *
               per_simulation / 16.0},
          // One simulation per evaluation of the search, plus the frequency responses of the
          // margins (about 3e-5 s per frequency and point, bantam's θ̂ and 64 corners assumed).
          // The sampled-data search: about 2 × (10 doublings + the bisections) probes of its cases.
          {ReviewStage::Robustness, (p.falsification.budget + 1.0) * per_simulation + p.margins.frequencies * 65 * 3e-5 +
                                        2.0 * (10.0 + p.sampled_data.bisections) *
                                            static_cast<double>(p.sampled_data.cases) * per_simulation}};
}

void ReviewOptions::validate() const { require_at_least("", "threads", threads, 0.0); }

ReviewResult run_review(const Configuration& configuration, const ReviewOptions& options) {
  options.validate();
  ReviewResult r;
  r.configuration = configuration;
  r.plan = review_plan(configuration, options.depth);
  r.skipped = options.skip;
  r.threads = resolve_threads(options.threads);
  ReviewPlan& plan = r.plan;
  plan.envelope.threads = plan.design.threads = plan.monte_carlo.threads = options.threads;
  plan.region.threads = plan.optimization.threads = options.threads;
  plan.sampled_data.monte_carlo.threads = options.threads;
  plan.margins.threads = options.threads;
  const Scenario& s = r.configuration.scenario;

  // The stages that prove something over the box need the interval analysis to take the
  // scenario's size; beyond it they are not run, and say why, while the others still run.
  try {
    require_box_analysis_size(s);
  } catch (const InputError& e) {
    for (ReviewStage stage : {ReviewStage::Box, ReviewStage::Envelope, ReviewStage::Design, ReviewStage::Optimization})
      if (!options.skip.count(stage)) r.not_run[stage] = e.what();
  }
  std::vector<std::pair<ReviewStage, double>> stages;
  for (const auto& st : review_stage_weights(plan))
    if (!options.skip.count(st.first) && !r.not_run.count(st.first)) stages.push_back(st);
  StageClock clock(stages, options.progress);
  std::mutex timings_mutex;
  auto run = [&](ReviewStage stage, auto&& body) {
    if (options.skip.count(stage) || r.not_run.count(stage)) return;
    clock.begin(stage);
    const Clock::time_point start = Clock::now();
    body();
    const std::lock_guard<std::mutex> lock(timings_mutex);
    r.timings.push_back({stage, seconds_since(start)});
    clock.end(stage);
  };

  // One prepared scenario (the ordered scenario, K, the N_d samples and their ζ blocks) for the
  // point, box, envelope and region stages; built by the first stage that needs it, so that its
  // errors are that stage's (the region stage, on the other track, may be first).
  std::shared_ptr<const PreparedScenario> prepared;
  std::mutex prepared_mutex;
  auto get_prepared = [&] {
    const std::lock_guard<std::mutex> lock(prepared_mutex);
    if (!prepared) prepared = prepare_scenario(s, certifier_sampling(plan.certification), true);
    return prepared;
  };
  // The region's certificates sample with the default options: they share it when it has those.
  const bool region_shares = certifier_sampling(plan.certification) == DisturbanceSamplingOptions{};

  // Two tracks side by side, each stage still spreading its own work over every core: the
  // certificate stages, the Monte Carlo study and the robustness stage in one, the region and
  // optimization stages in the other (about half the CPU time each on bantam).  The stages share
  // nothing but the scenario, the plan and the prepared scenario (read only once built), each
  // writes its own part of the result, and no number depends on the threads, so the result
  // is the one of running them one after the other.  (The design search is serial, so overlapping
  // it with other work is most of the gain.)  Under MPI with more than one process the second
  // track runs after the first, on the main thread: the Monte Carlo, region and optimization
  // stages make collective calls, which every rank must make in the same order and from its
  // main thread (solvers/distributed.hpp).
  const std::launch second_track_policy = process_count() > 1 ? std::launch::deferred : std::launch::async;
  auto second_track = std::async(second_track_policy, [&] {
    run(ReviewStage::Region, [&] {
      RegionSweepOptions ro = plan.region;
      ro.progress = [&](std::int64_t done, std::int64_t total) {
        clock.report(ReviewStage::Region, static_cast<double>(done) / static_cast<double>(std::max<std::int64_t>(total, 1)));
      };
      r.region = sweep_region(s, ro, region_shares ? get_prepared() : nullptr);
    });
    run(ReviewStage::Optimization, [&] {
      GainOptimizationOptions go = plan.optimization;
      const double per_evaluation = 1.0 / (go.budget + 2.0 * static_cast<double>(go.problem.validate_cases) /
                                                           static_cast<double>(std::max<std::int64_t>(go.problem.train_cases, 1)));
      go.progress = [&](const GainOptimizationProgress& p) {
        clock.report(ReviewStage::Optimization, p.stage == GainOptimizationStage::Validation
                         ? 1.0 - (2 - p.validation_done) * (1.0 - go.budget * per_evaluation) / 2.0
                         : p.evaluations * per_evaluation);
      };
      r.optimization = optimize_gains(s, go);
    });
  });

  run(ReviewStage::Point, [&] { r.point = Certifier(get_prepared(), plan.certification).analyze(nominal_point(s)); });
  run(ReviewStage::StepCheck, [&] { r.step = check_rk4_step(s, plan.monte_carlo.simulation); });
  std::optional<EnvelopeAnalyzer> analyzer;
  auto get_analyzer = [&]() -> const EnvelopeAnalyzer& {
    // The box stages sample with the default options: they share the point stage's samples when
    // those are the default's too.
    if (!analyzer) {
      if (get_prepared()->sampling == DisturbanceSamplingOptions{}) analyzer.emplace(get_prepared());
      else analyzer.emplace(s);
    }
    return *analyzer;
  };
  run(ReviewStage::Box, [&] {
    BoxCertificationOptions bo;
    bo.p_star = plan.p_star;
    bo.analysis = plan.box;
    bo.progress = [&](int done, int total) { clock.report(ReviewStage::Box, 0.3 + 0.7 * done / std::max(total, 1)); };
    r.box = certify(get_analyzer(), bo);
  });
  run(ReviewStage::Envelope, [&] {
    EnvelopeOptions eo = plan.envelope;
    eo.progress = [&](int done, int total) { clock.report(ReviewStage::Envelope, static_cast<double>(done) / std::max(total, 1)); };
    r.envelope = get_analyzer().sweep(eo);
  });
  run(ReviewStage::Design, [&] {
    DesignOptions d = plan.design;
    d.progress = [&](int done, int total) { clock.report(ReviewStage::Design, static_cast<double>(done) / std::max(total, 1)); };
    r.design = design(s, d);
  });
  run(ReviewStage::MonteCarlo, [&] {
    MonteCarloOptions mo = plan.monte_carlo;
    mo.series_sink = options.monte_carlo_series;
    mo.progress = [&](std::int64_t done, std::int64_t total) {
      clock.report(ReviewStage::MonteCarlo, static_cast<double>(done) / static_cast<double>(std::max<std::int64_t>(total, 1)));
    };
    r.monte_carlo = run_monte_carlo(s, mo);
    r.failure = r.monte_carlo->failure_probability(plan.failure);
  });
  run(ReviewStage::Robustness, [&] {
    RobustnessReview rb;
    // The criterion of `sjacert falsify`: the configured Monte Carlo one.
    rb.falsification = falsify(s, plan.falsification, r.configuration.run.montecarlo.criterion);
    clock.report(ReviewStage::Robustness, 0.4);
    rb.margins = loop_margins(s, plan.margins);
    clock.report(ReviewStage::Robustness, 0.6);
    rb.sampled_data = sampled_robustness(s, plan.sampled_data);
    r.robustness = std::move(rb);
  });
  second_track.get();  // rethrows what the second track threw (runs it first when deferred)
  // In the order of the stages, whichever finished first.
  std::sort(r.timings.begin(), r.timings.end(),
            [](const StageTiming& a, const StageTiming& b) { return a.stage < b.stage; });
  r.verdicts = review_verdicts(r);
  r.total_seconds = clock.elapsed();
  return r;
}

}  // namespace sjacert
