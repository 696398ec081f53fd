#include "analysis/region/region_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <fmt/format.h>

#include "analysis/simulation/batch_simulation.hpp"
#include "analysis/simulation/distributed_items.hpp"
#include "analysis/simulation/monte_carlo.hpp"
#include "analysis/certificate/parameter_point.hpp"
#include "model/input_error.hpp"
#include "model/validation.hpp"
#include "solvers/byte_codec.hpp"
#include "solvers/distributed.hpp"
#include "solvers/parallel_for.hpp"

namespace sjacert {

namespace {

/// One search of the flattened simulation loop.
struct Task {
  std::size_t scale = 0;
  enum Kind { Reference, Nominal, Worst } kind = Reference;
  int direction = 0;
};

void encode_direction(ByteWriter& w, const BasinDirection& d) {
  w.put_array(d.direction);
  w.put_i64(static_cast<std::int64_t>(d.status));
  w.put_double(d.radius);
  w.put_double(d.failing);
  w.put_i64(d.simulations);
  w.put_double(d.step);
  w.put_i64(d.step_halvings);
  w.put_i64(d.confirmed ? 1 : 0);
}

BasinDirection decode_direction(ByteReader& in) {
  BasinDirection d;
  in.get_array(d.direction);
  const std::int64_t status = in.get_i64();
  if (status < 0 || status >= static_cast<std::int64_t>(kBasinDirectionStatusNames.size()))
    throw ByteCodecError("malformed basin status");
  d.status = static_cast<BasinDirectionStatus>(status);
  d.radius = in.get_double();
  d.failing = in.get_double();
  d.simulations = static_cast<int>(in.get_i64());
  d.step = in.get_double();
  d.step_halvings = static_cast<int>(in.get_i64());
  d.confirmed = in.get_i64() != 0;
  return d;
}

}  // namespace

void RegionSweepOptions::validate(const Scenario& s) const {
  settings.validate("");
  simulation.validate("");
  criterion.validate("", "");
  require_positive("", "scale_min", scale_min);
  require_positive("", "scale_max", scale_max);
  if (!(scale_max >= scale_min))
    fail_constraint("", "scale_max", scale_max, fmt::format("must be at least scale_min = {}", format_value(scale_min)));
  require_at_least("", "scale_steps", scale_steps, 1.0);
  if (scale_steps > 10'000) fail_constraint("", "scale_steps", scale_steps, "must be at most 10000");
  if (axis && !(*axis >= 0 && *axis < s.n()))
    fail_constraint("", "axis", std::to_string(*axis + 1), fmt::format("is not a state index (1..{})", s.n()));
  if (beta_margin && !(std::isfinite(*beta_margin) && *beta_margin > 1.0))
    fail_constraint("", "beta_margin", *beta_margin, "must be a finite number above 1");
  require_at_least("", "threads", threads, 0.0);
}

RegionSweepOptions region_sweep_options(const RunSettings& run) {
  RegionSweepOptions o;
  o.settings = run.region;
  o.simulation = run.simulation;
  o.criterion = run.montecarlo.criterion;
  return o;
}

std::vector<double> region_scales(const RegionSweepOptions& o) {
  std::vector<double> c(static_cast<std::size_t>(o.scale_steps));
  const double l0 = std::log(o.scale_min), l1 = std::log(o.scale_max);
  for (int k = 0; k < o.scale_steps; ++k)
    c[static_cast<std::size_t>(k)] =
        o.scale_steps == 1 ? o.scale_min : std::exp(l0 + (l1 - l0) * static_cast<double>(k) / (o.scale_steps - 1));
  if (o.scale_steps > 1) c.back() = o.scale_max;  // exactly the requested end
  return c;
}

Eigen::VectorXd scaled_ks(const Eigen::VectorXd& k_s0, double c, std::optional<int> axis) {
  Eigen::VectorXd k = k_s0;
  if (axis) k(*axis) *= c;
  else k *= c;
  return k;
}

RegionSweepResult sweep_region(const Scenario& configured, const RegionSweepOptions& o,
                               std::shared_ptr<const PreparedScenario> prepared_scenario) {
  o.validate(configured);
  // The region is that of the continuous controller (the certificate's): every simulation of
  // the sweep, on the batched kernel or through simulate(), runs it, whatever the configured
  // sample period and delay (the report says so when they are set).
  Scenario scenario = configured;
  scenario.controller.sample_period = 0.0;
  scenario.controller.delay = 0.0;
  AttractionRegionOptions ao;
  ao.rho_f = o.settings.rho_f;
  // The certificate does not depend on the sample period and delay: a scenario prepared with
  // them is the one prepared without.
  const AttractionRegionAnalyzer analyzer =
      prepared_scenario ? AttractionRegionAnalyzer(std::move(prepared_scenario), ao) : AttractionRegionAnalyzer(scenario, ao);
  const int threads = resolve_threads(threads_per_process(o.threads));

  RegionSweepResult r;
  r.seed = o.settings.seed;
  r.axis = o.axis;
  r.rho_f = o.settings.rho_f;
  r.k_s0 = scenario.gains.k_s;
  r.sampled_controller = configured.controller.sampled();
  r.radius_method = analyzer.radius_method();
  r.sampling_message = analyzer.certifier().sampling_message();
  r.time_samples = analyzer.certifier().time_samples();
  r.threads_used = threads;
  r.theta = o.deviation ? point_from_deviation(scenario, *o.deviation, "deviation") : nominal_point(scenario);

  // The controller: β from the configuration or from the margin at the analysis point.
  const PointCertificate cert = analyzer.certificate(r.theta);
  r.beta_required = cert.beta_required;
  r.beta = scenario.gains.beta;
  if (o.beta_margin && std::isfinite(cert.beta_required)) {
    r.beta_source = BetaSource::Margin;
    r.beta_margin = *o.beta_margin;
    r.beta = Eigen::VectorXd::Constant(scenario.n(), *o.beta_margin * cert.beta_required);
    // A margin near the largest double overflows: refused rather than a table of infinite gains.
    if (!r.beta.allFinite())
      fail_constraint("", "beta_margin", *o.beta_margin,
                      fmt::format("times beta_required {} is {}, not a finite gain", format_value(cert.beta_required),
                                  format_value(*o.beta_margin * cert.beta_required)));
  }
  r.point = analyzer.prepare(r.theta, r.beta);

  // Box points, prepared once (nothing there depends on k_s).
  const BoxSamples box = sample_parameter_box(scenario, o.settings.box_samples, o.settings.seed);
  r.box_vertices = box.vertices;
  r.box_uniform = box.uniform;
  const auto box_count = static_cast<std::int64_t>(box.points.size());
  const std::vector<double> scales = region_scales(o);
  const auto scale_count = static_cast<std::int64_t>(scales.size());
  const bool simulate_basins = o.basins == RegionBasins::Simulate;
  const int D = o.settings.directions;
  std::int64_t total = 0;  // set once the simulations are known
  std::int64_t offset = 0;
  ParallelForOptions po;
  po.threads = threads;
  po.progress = [&](std::int64_t done, std::int64_t) {
    if (o.progress) o.progress(offset + done, total);
  };

  total = box_count + scale_count + scale_count * (1 + (simulate_basins ? 2 * D : 0));  // an upper bound
  std::vector<RegionPoint> prepared(box.points.size());
  parallel_for(
      box_count,
      [&](std::int64_t k, int) {
        prepared[static_cast<std::size_t>(k)] = analyzer.prepare(box.points[static_cast<std::size_t>(k)], r.beta);
      },
      po);
  offset += box_count;
  for (const RegionPoint& p : prepared) r.beta_required_box_max = std::max(r.beta_required_box_max, p.certificate.beta_required);

  // Certificates per scale.
  r.points.resize(scales.size());
  parallel_for(
      scale_count,
      [&](std::int64_t k, int) {
        RegionScalePoint& sp = r.points[static_cast<std::size_t>(k)];
        sp.scale = scales[static_cast<std::size_t>(k)];
        sp.k_s = scaled_ks(scenario.gains.k_s, sp.scale, o.axis);
        sp.point_paper = analyzer.certified_set(r.point, sp.k_s, LyapunovTest::Paper);
        sp.point_W = analyzer.certified_set(r.point, sp.k_s, LyapunovTest::W);
        sp.box_paper = box_region(analyzer, prepared, sp.k_s, LyapunovTest::Paper);
        sp.box_W = box_region(analyzer, prepared, sp.k_s, LyapunovTest::W);
        sp.worst_index = sp.box_W.worst_index;
        sp.worst_theta = sp.worst_index >= 0 ? box.points[static_cast<std::size_t>(sp.worst_index)] : r.theta;
      },
      po);
  offset += scale_count;

  // Exact windows of the tests at the analysis point (uniform scaling, ρ_f(0) = 0).
  if (r.point.certificate.status == PointCertificateStatus::Decomposed) {
    const TestWindows w = analyzer.certifier().scaling_windows(r.point.certificate, scenario.gains.k_s);
    // With the μ1 sign printed in (16) no scale certifies anything, whatever the k_s tests say.
    const bool convergent = scenario.controller.mu1_sign == Mu1Sign::Convergent;
    const bool exact = !o.axis && analyzer.rho_f(0.0) == 0.0 && convergent;
    auto convert = [&](const TestWindow& t) {
      ScaleThreshold s;
      s.available = exact;
      s.none = t.none;
      s.lower = t.lower;
      s.upper = t.upper;
      s.message = exact        ? t.message
                  : convergent ? "not available (scaling one axis, or rho_f(0) > 0): see the grid"
                               : "not available: controller.mu1_sign = \"paper\" certifies nothing at any scale";
      return s;
    };
    r.threshold_paper = convert(w.paper);
    r.threshold_W = convert(w.W);
  }

  // Simulations: the reference run and both basins of every scale, flattened.
  BasinOptions bo = basin_options(o.settings, o.simulation, o.criterion);
  bo.directions = D;
  bo.threads = threads;
  bo.batched = o.batched;
  r.basin_options = bo;
  std::vector<Scenario> gains(scales.size(), scenario);
  std::vector<StableStep> step_nominal(scales.size()), step_worst(scales.size());
  for (std::size_t k = 0; k < scales.size(); ++k) {
    gains[k].gains.k_s = r.points[k].k_s;
    gains[k].gains.beta = r.beta;
    // RK4 at its stable step where that fits the run budget, else the exponential integrator
    // (basin_step, analysis/region/basin.hpp).
    step_nominal[k] = basin_step(gains[k], r.theta, bo);
    step_worst[k] = basin_step(gains[k], r.points[k].worst_theta, bo);
  }
  const Eigen::MatrixXd directions = basin_directions(scenario.n(), D, o.settings.seed);
  auto affordable = [&](const StableStep& st) { return basin_affordable(st, bo); };
  std::vector<Task> tasks;
  for (std::size_t k = 0; k < scales.size(); ++k) {
    if (affordable(step_nominal[k])) tasks.push_back({k, Task::Reference, 0});
    if (!simulate_basins) continue;
    if (affordable(step_nominal[k]))
      for (int d = 0; d < D; ++d) tasks.push_back({k, Task::Nominal, d});
    if (affordable(step_worst[k]))
      for (int d = 0; d < D; ++d) tasks.push_back({k, Task::Worst, d});
  }
  total = offset + static_cast<std::int64_t>(tasks.size());
  std::vector<BasinDirection> found(tasks.size());
  std::vector<SimulationResult> reference(scales.size());
  // The settings a scale's reference run uses (and reports): the configured ones at that scale's
  // integrator and stable step, whichever simulator runs it.
  auto reference_settings = [&](std::size_t scale) {
    SimulationSettings s = o.simulation;
    s.integrator = step_nominal[scale].method;
    s.step = step_nominal[scale].step;
    return s;
  };
  // The tasks are shared by the processes of an MPI run (analysis/simulation/distributed_items.hpp): each
  // computes its slice, and every process decodes every slice into the same places.
  // The reference runs one by one (one per scale, each a batch of one with RK4); the direction
  // searches of the slice all together, batched where they share a scale and step
  // (search_directions).
  auto run_slice = [&](std::int64_t first, std::int64_t count) {
    std::vector<std::int64_t> runs, searched;
    std::vector<DirectionTask> searches;
    for (std::int64_t i = first; i < first + count; ++i) {
      const Task& t = tasks[static_cast<std::size_t>(i)];
      if (t.kind == Task::Reference) {
        runs.push_back(i);
        continue;
      }
      const bool worst = t.kind == Task::Worst;
      searched.push_back(i);
      searches.push_back({&gains[t.scale], worst ? &r.points[t.scale].worst_theta : &r.theta,
                          directions.col(t.direction), (worst ? step_worst : step_nominal)[t.scale].step,
                          (worst ? step_worst : step_nominal)[t.scale].method});
    }
    parallel_for(
        static_cast<std::int64_t>(runs.size()),
        [&](std::int64_t k, int) {
          const Task& t = tasks[static_cast<std::size_t>(runs[static_cast<std::size_t>(k)])];
          const StableStep& st = step_nominal[t.scale];
          if (o.batched && runs_on_batched_kernel(gains[t.scale], st.method)) {  // a batch of one: simulate()'s numbers
            BatchSimulationOptions bs;
            bs.simulation = reference_settings(t.scale);
            bs.tail_fraction = o.criterion.tail_fraction;
            reference[t.scale] = simulate_batched(gains[t.scale], r.theta, bs);
            reference[t.scale].settings = bs.simulation;
            return;
          }
          SimulationOptions so;
          so.settings = reference_settings(t.scale);
          so.recording = SeriesRecording::Off;
          so.tail_fraction = o.criterion.tail_fraction;
          reference[t.scale] = simulate(gains[t.scale], r.theta, so);
        },
        po);
    offset += static_cast<std::int64_t>(runs.size());
    BasinOptions search = bo;
    search.progress = po.progress;
    std::vector<BasinDirection> results = search_directions(searches, search);
    for (std::size_t k = 0; k < searched.size(); ++k)
      found[static_cast<std::size_t>(searched[k])] = std::move(results[k]);
  };
  const std::vector<std::string> slices = compute_across_processes(
      static_cast<std::int64_t>(tasks.size()), [&](std::int64_t first, std::int64_t count) {
        run_slice(first, count);
        if (process_count() == 1) return std::string();  // alone: the results are in place
        ByteWriter w;
        for (std::int64_t i = first; i < first + count; ++i) {
          const Task& t = tasks[static_cast<std::size_t>(i)];
          if (t.kind == Task::Reference) put_simulation_outcome(w, reference[t.scale]);
          else encode_direction(w, found[static_cast<std::size_t>(i)]);
        }
        return w.take();
      });
  if (process_count() > 1) {
    std::int64_t i = 0;
    for (const std::string& bytes : slices) {
      ByteReader in(bytes);
      for (; !in.done(); ++i) {
        const Task& t = tasks[static_cast<std::size_t>(i)];
        if (t.kind == Task::Reference) {
          reference[t.scale].settings = reference_settings(t.scale);
          get_simulation_outcome(in, reference[t.scale]);
        }
        else found[static_cast<std::size_t>(i)] = decode_direction(in);
      }
    }
  }

  // Assemble (the tasks are in scale order: reference, nominal directions, worst directions).
  std::size_t next = 0;
  auto take = [&](std::size_t k, Task::Kind kind) {
    std::vector<BasinDirection> out;
    while (next < tasks.size() && tasks[next].scale == k && tasks[next].kind == kind) out.push_back(std::move(found[next++]));
    return out;
  };
  for (std::size_t k = 0; k < scales.size(); ++k) {
    RegionScalePoint& sp = r.points[k];
    if (next < tasks.size() && tasks[next].scale == k && tasks[next].kind == Task::Reference) {
      ++next;
      const SimulationResult& ref = reference[k];
      ReferenceRun run;
      run.status = ref.status;
      run.peak_u = ref.summary.peak_u;
      run.clipped_time = ref.summary.clipped_time;
      run.tail_max_error = ref.summary.tail_max_error;
      run.converged = converged(ref, o.criterion);
      run.step = step_nominal[k].step;
      run.method = step_nominal[k].method;
      sp.reference = run;
    }
    if (!simulate_basins) continue;
    std::vector<BasinDirection> nominal = take(k, Task::Nominal);
    sp.basin = affordable(step_nominal[k]) ? summarize_basin(r.theta, std::move(nominal), step_nominal[k], bo)
                                           : skipped_basin(r.theta, step_nominal[k], bo);
    std::vector<BasinDirection> worst = take(k, Task::Worst);
    sp.basin_worst = affordable(step_worst[k]) ? summarize_basin(sp.worst_theta, std::move(worst), step_worst[k], bo)
                                               : skipped_basin(sp.worst_theta, step_worst[k], bo);
    if (sp.basin->status == BasinStatus::Found) {
      auto ratio = [&](const CertifiedSet& c) -> std::optional<double> {
        if (c.status != RegionStatus::Certified || !(c.radius > 0.0)) return std::nullopt;
        return sp.basin->min_radius / c.radius;
      };
      sp.conservatism_paper = ratio(sp.point_paper);
      sp.conservatism_W = ratio(sp.point_W);
      sp.conservatism_lower_bound = sp.basin->min_beyond_limit;
    }
  }

  // The simulated guard limit along the basin's directions, at every scale whose basin ran (each
  // process computes all of them: the searches are short and deterministic).
  if (simulate_basins) {
    std::vector<std::pair<std::size_t, int>> clip_tasks;
    for (std::size_t k = 0; k < scales.size(); ++k)
      if (affordable(step_nominal[k]))
        for (int d = 0; d < D; ++d) clip_tasks.emplace_back(k, d);
    std::vector<DirectionTask> clip_searches;
    for (const auto& [k, d] : clip_tasks)
      clip_searches.push_back({&gains[k], &r.theta, directions.col(d), step_nominal[k].step, step_nominal[k].method});
    offset = total;
    total += static_cast<std::int64_t>(clip_tasks.size());
    const std::vector<GuardClipDirection> clips = search_guard_clips(clip_searches, bo);
    if (o.progress) o.progress(total, total);
    std::size_t i = 0;
    for (std::size_t k = 0; k < scales.size(); ++k) {
      if (!affordable(step_nominal[k])) continue;
      std::vector<GuardClipDirection> per(clips.begin() + static_cast<std::ptrdiff_t>(i),
                                          clips.begin() + static_cast<std::ptrdiff_t>(i + static_cast<std::size_t>(D)));
      i += static_cast<std::size_t>(D);
      r.points[k].guard_clip = summarize_guard_clip(std::move(per), bo);
    }
  }

  // Summary.
  for (const RegionScalePoint& sp : r.points) {
    if (!r.first_certified_scale && sp.point_paper.status == RegionStatus::Certified) r.first_certified_scale = sp.scale;
    if (!r.first_certified_scale_W && sp.point_W.status == RegionStatus::Certified) r.first_certified_scale_W = sp.scale;
    if (!r.first_certified_scale_box && sp.box_paper.status == RegionStatus::Certified)
      r.first_certified_scale_box = sp.scale;
    if (!r.first_certified_scale_box_W && sp.box_W.status == RegionStatus::Certified)
      r.first_certified_scale_box_W = sp.scale;
    if (sp.basin && sp.basin->status != BasinStatus::NotSimulated &&
        (!r.best_scale || sp.basin->min_radius > r.best_basin_min)) {
      r.best_scale = sp.scale;
      r.best_basin_min = sp.basin->min_radius;
      r.best_beyond_limit = sp.basin->min_beyond_limit;
    }
  }
  const bool certified = r.first_certified_scale || r.first_certified_scale_W;
  r.status = certified ? RegionSweepStatus::Certified : RegionSweepStatus::NotCertified;
  if (certified) {
    r.message = fmt::format("a certified set exists from c = {} ((46)) / c = {} (W) on the grid",
                            r.first_certified_scale ? fmt::format("{:.4g}", *r.first_certified_scale) : "none",
                            r.first_certified_scale_W ? fmt::format("{:.4g}", *r.first_certified_scale_W) : "none");
  } else {
    // The reason, from the point's k_s-independent conditions or the W test at the largest scale.
    const std::string& why = r.point.status != RegionStatus::Certified || r.points.empty()
                                 ? r.point.message
                                 : r.points.back().point_W.message;
    const std::string prefix = "no certified set: ";
    r.message = "no certified set at any scale of the grid (" +
                (why.rfind(prefix, 0) == 0 ? why.substr(prefix.size()) : why) + ")";
  }
  return r;
}

}  // namespace sjacert
