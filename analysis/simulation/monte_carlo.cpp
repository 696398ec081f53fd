#include "analysis/simulation/monte_carlo.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <unistd.h>

#include <fmt/format.h>

#include "analysis/simulation/batch_simulation.hpp"
#include "analysis/simulation/distributed_items.hpp"
#include "model/enum_names.hpp"
#include "model/input_error.hpp"
#include "model/validation.hpp"
#include "solvers/byte_codec.hpp"
#include "solvers/distributed.hpp"
#include "solvers/parallel_for.hpp"
#include "solvers/random_stream.hpp"

namespace sjacert {

namespace {

void check_bounds(const RelativeBounds& b, Eigen::Index m, std::string_view key) {
  if (b.minus.size() != m || b.plus.size() != m)
    throw InputError(std::string(key), fmt::format("expected {} entries (one per SJA array), got {}", m, b.minus.size()));
  for (Eigen::Index i = 0; i < m; ++i) {
    const std::string k = fmt::format("{}[{}]", key, i);
    if (!(b.minus(i) >= 0.0 && b.minus(i) < 1.0)) fail_constraint("", k, b.minus(i), "must lie in [0, 1)");
    require_non_negative("", k, b.plus(i));
  }
}

/// θ̂·r with r uniform on [1 − minus, 1 + plus]: r = 1 + w·(2u − 1) + c with half-width
/// w = (minus + plus)/2 and centre offset c = (plus − minus)/2.  For a symmetric box w = d
/// exactly and c = 0, so r = 1 + d(2u − 1) bit for bit.
double draw_ratio(double minus, double plus, RandomStream& stream) {
  const double w = 0.5 * (minus + plus), c = 0.5 * (plus - minus);
  return 1.0 + w * stream.uniform_symmetric() + c;
}

}  // namespace

CaseRange shard_cases(std::int64_t cases, std::int64_t shard, std::int64_t shards) {
  const std::int64_t base = cases / shards, extra = cases % shards;
  return {shard * base + std::min(shard, extra), base + (shard < extra ? 1 : 0)};
}

DeviationBox scenario_deviation_box(const Scenario& s) { return {s.uncertainty.theta1, s.uncertainty.theta2}; }

namespace {

constexpr double kGiB = 1024.0 * 1024.0 * 1024.0;

/// The memory of this machine, or 0 when it cannot be told.
double physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
}

/// What a study's results hold: per case the record, its parameters and ratios, and with
/// recording its time series (t, x, x_m, e, f, u_d, u, v and the clip flags per sample).
double study_bytes(const Scenario& s, const MonteCarloOptions& o, std::int64_t cases) {
  const double m = s.m();
  const double counted = static_cast<double>(std::max<std::int64_t>(cases, 0));
  double bytes = (sizeof(MonteCarloCase) + 8.0 * 6.0 * m + 64.0) * counted;
  if (o.recording == SeriesRecording::Record) {
    const double slice = static_cast<double>(o.slice_cases > 0 ? o.slice_cases : stream_chunk_cases(s, o.simulation));
    const double held = o.series_sink ? std::min(counted, slice) : counted;
    bytes += held * case_series_bytes(s, o.simulation);
  }
  return bytes;
}

}  // namespace

void MonteCarloOptions::validate(const Scenario& s) const {
  settings.validate("");
  simulation.validate("");
  require_at_least("", "threads", threads, 0.0);
  require_at_least("", "slice_cases", static_cast<double>(slice_cases), 0.0);
  if (box) {
    check_bounds(box->theta1, s.m(), "deviation (theta1)");
    check_bounds(box->theta2, s.m(), "deviation (theta2)");
  }
  // Every case's result is held until the study ends: refuse a study that cannot fit in memory
  // before it starts, rather than fail (or be killed) on its way.
  const std::int64_t cases = range ? range->count : settings.cases;
  const double bytes = study_bytes(s, *this, cases);
  const double memory = physical_memory_bytes();
  if (memory > 0.0 && bytes > 0.8 * memory)
    fail_constraint("", "cases", static_cast<double>(cases),
                    fmt::format("would hold about {:.3g} GiB of results{}, more than 80 % of this machine's {:.3g} GiB: "
                                "run fewer cases{}",
                                bytes / kGiB, recording == SeriesRecording::Record ? " with every case's time series" : "",
                                memory / kGiB,
                                recording == SeriesRecording::Record ? ", or without the time series" : ", or shards"));
}

double case_series_bytes(const Scenario& s, const SimulationSettings& sim) {
  // Per sample: t, x, x_m, e, f (n each), u_d, u, v (m each) as doubles, the clip flags as bytes.
  const double n = s.n(), m = s.m();
  const double samples = std::floor(sim.horizon / sim.record_interval) + 2.0;
  return samples * (8.0 * (1.0 + 4.0 * n + 3.0 * m) + m);
}

std::int64_t stream_chunk_cases(const Scenario& s, const SimulationSettings& sim) {
  const double fit = std::floor(kStreamSliceBytes / std::max(1.0, case_series_bytes(s, sim)));
  return std::max<std::int64_t>(64, fit >= 1e9 ? std::int64_t{1000000000} : static_cast<std::int64_t>(fit));
}

MonteCarloOptions monte_carlo_options(const RunSettings& run) {
  MonteCarloOptions o;
  o.settings = run.montecarlo;
  o.simulation = run.simulation;
  return o;
}

SjaParameters draw_case(const Scenario& s, const DeviationBox& box, std::uint64_t seed, std::uint64_t index) {
  RandomStream stream(seed, index);
  const Eigen::Index m = s.m();
  SjaParameters p{Eigen::VectorXd(m), Eigen::VectorXd(m)};
  for (Eigen::Index i = 0; i < m; ++i)
    p.theta1(i) = s.theta_hat.theta1(i) * draw_ratio(box.theta1.minus(i), box.theta1.plus(i), stream);
  for (Eigen::Index i = 0; i < m; ++i)
    p.theta2(i) = s.theta_hat.theta2(i) * draw_ratio(box.theta2.minus(i), box.theta2.plus(i), stream);
  return p;
}

namespace {

/// Cases [first, first + count) of the study, computed in this process.
std::vector<MonteCarloCase> run_cases(const Scenario& s, const MonteCarloOptions& options, const DeviationBox& box,
                                      std::int64_t first, std::int64_t count, int threads, int& threads_used) {
  std::vector<MonteCarloCase> out(static_cast<std::size_t>(count));
  const std::uint64_t seed = options.settings.seed;
  const ConvergenceCriterion& criterion = options.settings.criterion;
  auto describe = [&](MonteCarloCase& c, std::int64_t k, const SjaParameters& theta) {
    c.index = k;
    c.theta1_ratio = theta.theta1.cwiseQuotient(s.theta_hat.theta1);
    c.theta2_ratio = theta.theta2.cwiseQuotient(s.theta_hat.theta2);
    c.max_relative_deviation = std::max((c.theta1_ratio.array() - 1.0).abs().maxCoeff(),
                                        (c.theta2_ratio.array() - 1.0).abs().maxCoeff());
  };
  auto judge = [&](MonteCarloCase& c) { c.converged = converged(c.simulation, criterion); };

  // auto is decided once for the study (over the scenario's θ1 box), so every case uses one method.
  const Integrator method = resolved_integrator(s, options.simulation);
  if (runs_on_batched_kernel(s, method)) {
    // At a fixed step, the continuous controller: the batched kernel, one case per SIMD lane, which gives each
    // case the summary and the time series simulate() gives it (analysis/simulation/batch_simulation.hpp),
    // whatever the other cases of its batch.
    std::vector<SjaParameters> thetas(static_cast<std::size_t>(count));
    threads_used = parallel_for(
        count,
        [&](std::int64_t i, int) {
          thetas[static_cast<std::size_t>(i)] = draw_case(s, box, seed, static_cast<std::uint64_t>(first + i));
        },
        {.threads = threads, .progress = {}});
    BatchSimulationOptions batch;
    batch.simulation = options.simulation;
    batch.simulation.integrator = method;
    batch.tail_fraction = criterion.tail_fraction;
    batch.threads = threads;
    batch.progress = options.progress;
    batch.recording = options.recording;
    BatchSimulationResult simulated = simulate_batch(s, thetas, batch);
    const RunStepCheck step_check(s, batch.simulation);  // what simulate() checks for each case
    for (std::int64_t i = 0; i < count; ++i) {
      const auto j = static_cast<std::size_t>(i);
      MonteCarloCase& c = out[j];
      describe(c, first + i, thetas[j]);
      c.simulation = to_simulation_result(std::move(simulated.cases[j]), thetas[j], batch.simulation, step_check(thetas[j]));
      judge(c);
    }
    return out;
  }
  SimulationOptions sim_options;
  sim_options.settings = options.simulation;
  sim_options.settings.integrator = method;
  sim_options.recording = options.recording;
  sim_options.tail_fraction = criterion.tail_fraction;

  ParallelForOptions po;
  po.threads = threads;
  po.progress = options.progress;
  threads_used = parallel_for(
      count,
      [&](std::int64_t i, int) {
        MonteCarloCase& c = out[static_cast<std::size_t>(i)];
        const SjaParameters theta = draw_case(s, box, seed, static_cast<std::uint64_t>(first + i));
        describe(c, first + i, theta);
        c.simulation = simulate(s, theta, sim_options);
        judge(c);
      },
      po);
  return out;
}

void put_bounds(ByteWriter& w, const RelativeBounds& b) {
  w.put_array(b.minus);
  w.put_array(b.plus);
}
RelativeBounds get_bounds(ByteReader& r) {
  RelativeBounds b;
  r.get_array(b.minus);
  r.get_array(b.plus);
  return b;
}

template <typename E>
E get_enum(ByteReader& r) {
  const std::int64_t v = r.get_i64();
  if (v < 0 || v >= static_cast<std::int64_t>(enum_names(E{}).size())) throw ByteCodecError("malformed enumeration value");
  return static_cast<E>(v);
}

}  // namespace

std::optional<std::string> case_inconsistency(const Scenario& s, const MonteCarloResult& study, const MonteCarloCase& c) {
  const Eigen::Index m = s.m();
  const SimulationResult& r = c.simulation;
  const SimulationSummary& y = r.summary;
  auto sized = [m](const Eigen::VectorXd& v) { return v.size() == m; };
  if (!sized(c.theta1_ratio) || !sized(c.theta2_ratio) || !sized(r.theta.theta1) || !sized(r.theta.theta2))
    return fmt::format("expected {} entries (one per SJA array) in theta1_ratio, theta2_ratio and theta", m);
  if (!c.theta1_ratio.allFinite() || !c.theta2_ratio.allFinite() || !r.theta.theta1.allFinite() ||
      !r.theta.theta2.allFinite() || !std::isfinite(c.max_relative_deviation))
    return std::string("a parameter ratio or parameter is not finite");
  // The stored ratio is (θ̂·r)/θ̂, within a few rounding errors of the drawn r, which lies in
  // [1 − minus, 1 + plus] (draw_ratio).
  constexpr double kRatioSlack = 8.0 * std::numeric_limits<double>::epsilon();
  for (const auto& [name, ratio, bounds] :
       {std::tuple{"theta1_ratio", &c.theta1_ratio, &study.box.theta1}, std::tuple{"theta2_ratio", &c.theta2_ratio, &study.box.theta2}})
    for (Eigen::Index i = 0; i < m; ++i) {
      const double lo = 1.0 - bounds->minus(i), hi = 1.0 + bounds->plus(i), v = (*ratio)(i);
      if (!(v > 0.0 && v >= lo * (1.0 - kRatioSlack) && v <= hi * (1.0 + kRatioSlack)))
        return fmt::format("{}[{}] = {:g} is outside the study's box [{:g}, {:g}]", name, i, v, lo, hi);
    }
  const SjaParameters drawn = draw_case(s, study.box, study.seed, static_cast<std::uint64_t>(c.index));
  if (r.theta.theta1 != drawn.theta1 || r.theta.theta2 != drawn.theta2 ||
      c.theta1_ratio != drawn.theta1.cwiseQuotient(s.theta_hat.theta1) ||
      c.theta2_ratio != drawn.theta2.cwiseQuotient(s.theta_hat.theta2))
    return fmt::format("its parameters are not the draw of case {} of seed {}", c.index, study.seed);
  const double deviation = std::max((c.theta1_ratio.array() - 1.0).abs().maxCoeff(), (c.theta2_ratio.array() - 1.0).abs().maxCoeff());
  if (c.max_relative_deviation != deviation)
    return fmt::format("max_relative_deviation = {:g}, but its ratios give {:g}", c.max_relative_deviation, deviation);
  const bool completed = r.status == SimulationStatus::Completed;
  // An unfinished run has no final or tail error: the simulator records +inf there.
  for (const auto& [name, v] : {std::pair{"final_error", y.final_error}, std::pair{"tail_max_error", y.tail_max_error}})
    if (std::isnan(v) || v < 0.0 || (completed && !std::isfinite(v)))
      return fmt::format("{} = {:g} (must be {})", name, v, completed ? "finite and >= 0 for a completed run" : ">= 0");
  for (const auto& [name, v] : {std::pair{"rms_error", y.rms_error}, std::pair{"max_error", y.max_error},
                                std::pair{"peak_u", y.peak_u}, std::pair{"u_limit_use", y.u_limit_use},
                                std::pair{"v_limit_use", y.v_limit_use}, std::pair{"clipped_time", y.clipped_time},
                                std::pair{"end_time", y.end_time}})
    if (!(std::isfinite(v) && v >= 0.0)) return fmt::format("{} = {:g} (must be finite and >= 0)", name, v);
  if (!std::isfinite(y.peak_v)) return fmt::format("peak_v = {:g} (must be finite)", y.peak_v);
  if (y.steps < 0 || y.rejected_steps < 0 || y.forced_steps < 0) return std::string("a negative step count");
  if (r.series.samples() != 0 || r.series.x.size() || r.series.xm.size() || r.series.e.size() || r.series.u_d.size() ||
      r.series.u.size() || r.series.v.size() || r.series.f.size() || r.series.clipped.size())
    return std::string("holds a time series (stored cases are summaries)");
  const bool converged = sjacert::converged(r, study.criterion);
  if (c.converged != converged)
    return fmt::format(
        "recorded as {}, but status {} with a tail error of {:g} against the tolerance {:g}{} makes it {}",
        c.converged ? "converged" : "not converged", to_string(r.status), y.tail_max_error, study.criterion.tolerance,
        r.step_stability == StepStability::Unstable ? " at an unstable RK4 step" : "",
        converged ? "converged" : "not converged");
  return std::nullopt;
}

MonteCarloResult run_monte_carlo(const Scenario& s, const MonteCarloOptions& options) {
  options.validate(s);
  const std::int64_t cases = options.settings.cases;
  const CaseRange range = options.range.value_or(CaseRange{0, cases});
  if (range.first < 0 || range.count < 0 || range.first > cases || range.count > cases - range.first)
    throw InputError("", fmt::format("cases {}..{} are not within the study's {} cases", range.first,
                                     range.first + range.count - 1, cases));
  MonteCarloResult result;
  result.study_cases = cases;
  result.seed = options.settings.seed;
  result.box = options.box ? *options.box : scenario_deviation_box(s);
  result.criterion = options.settings.criterion;
  result.simulation = options.simulation;

  const bool spread = options.distribution == CaseDistribution::AcrossProcesses && process_count() > 1;
  const int threads = spread ? threads_per_process(options.threads) : options.threads;
  result.processes = spread ? process_count() : 1;
  // Cases [first, first + count) of the study, over the ranks or here.
  auto run_slice = [&](const MonteCarloOptions& o, std::int64_t first, std::int64_t count) {
    if (!spread) return run_cases(s, o, result.box, first, count, threads, result.threads_used);
    const std::vector<std::string> slices =
        compute_across_processes(count, [&](std::int64_t from, std::int64_t size) {
          return encode_cases(run_cases(s, o, result.box, first + from, size, threads, result.threads_used));
        });
    std::vector<MonteCarloCase> cases;
    cases.reserve(static_cast<std::size_t>(count));
    for (const std::string& bytes : slices)
      for (MonteCarloCase& c : decode_cases(bytes, options.simulation)) cases.push_back(std::move(c));
    return cases;
  };
  const bool recorded = options.recording == SeriesRecording::Record;
  const bool streamed = recorded && options.series_sink;
  if (recorded && !streamed) {
    result.cases = run_slice(options, range.first, range.count);
  } else {
    // Slice by slice, so that the work space of one slice (drawn parameters, the kernel's
    // results, with a sink the series) is all that is held beside the summaries; streamed, each
    // slice goes to the sink with its series, then is kept without them.
    const std::int64_t chunk = options.slice_cases > 0 ? options.slice_cases
                               : streamed              ? stream_chunk_cases(s, options.simulation)
                                                       : kSummarySliceCases;
    result.cases.reserve(static_cast<std::size_t>(range.count));
    MonteCarloOptions slice_options = options;
    std::int64_t done = 0;
    if (options.progress)
      slice_options.progress = [&](std::int64_t finished, std::int64_t) { options.progress(done + finished, range.count); };
    for (; done < range.count;) {
      const std::int64_t count = std::min(chunk, range.count - done);
      std::vector<MonteCarloCase> cases = run_slice(slice_options, range.first + done, count);
      if (streamed) options.series_sink(cases);
      for (MonteCarloCase& c : cases) {
        c.simulation.series = TimeSeries{};
        result.cases.push_back(std::move(c));
      }
      done += count;
    }
  }
  tally_cases(result);
  return result;
}

void tally_cases(MonteCarloResult& result) {
  result.total = static_cast<std::int64_t>(result.cases.size());
  result.converged = result.diverged = result.unstable_step = 0;
  result.worst_index = -1;
  double worst = -1.0;
  for (const MonteCarloCase& c : result.cases) {
    if (c.converged) ++result.converged;
    if (c.simulation.status == SimulationStatus::Diverged) ++result.diverged;
    if (c.simulation.step_stability == StepStability::Unstable) ++result.unstable_step;
    if (c.simulation.summary.tail_max_error > worst) {
      worst = c.simulation.summary.tail_max_error;
      result.worst_index = c.index;
    }
  }
}

void put_simulation_outcome(ByteWriter& w, const SimulationResult& r) {
  w.put_i64(static_cast<std::int64_t>(r.status));
  w.put_i64(static_cast<std::int64_t>(r.step_stability));
  w.put_string(r.message);
  const SimulationSummary& m = r.summary;
  for (double v : {m.final_error, m.tail_max_error, m.rms_error, m.max_error, m.peak_u, m.peak_v, m.u_limit_use,
                   m.v_limit_use, m.clipped_time, m.end_time})
    w.put_double(v);
  for (std::int64_t v : {m.steps, m.rejected_steps, m.forced_steps}) w.put_i64(v);
}

void get_simulation_outcome(ByteReader& r, SimulationResult& s) {
  s.status = get_enum<SimulationStatus>(r);
  s.step_stability = get_enum<StepStability>(r);
  s.message = r.get_string();
  SimulationSummary& m = s.summary;
  for (double* v : {&m.final_error, &m.tail_max_error, &m.rms_error, &m.max_error, &m.peak_u, &m.peak_v,
                    &m.u_limit_use, &m.v_limit_use, &m.clipped_time, &m.end_time})
    *v = r.get_double();
  for (std::int64_t* v : {&m.steps, &m.rejected_steps, &m.forced_steps}) *v = r.get_i64();
}

std::string encode_cases(const std::vector<MonteCarloCase>& cases) {
  ByteWriter w;
  w.put_u64(cases.size());
  for (const MonteCarloCase& c : cases) {
    w.put_i64(c.index);
    w.put_array(c.theta1_ratio);
    w.put_array(c.theta2_ratio);
    w.put_double(c.max_relative_deviation);
    w.put_i64(c.converged ? 1 : 0);
    const SimulationResult& r = c.simulation;
    put_simulation_outcome(w, r);
    w.put_array(r.theta.theta1);
    w.put_array(r.theta.theta2);
    const TimeSeries& t = r.series;
    w.put_array(t.t);
    for (const Eigen::MatrixXd* a : {&t.x, &t.xm, &t.e, &t.u_d, &t.u, &t.v, &t.f}) w.put_array(*a);
    w.put_array(t.clipped);
  }
  return w.take();
}

std::vector<MonteCarloCase> decode_cases(std::string_view bytes, const SimulationSettings& settings) {
  ByteReader r(bytes);
  const std::uint64_t n = r.get_u64();
  if (n > r.remaining()) throw ByteCodecError("malformed case count");
  std::vector<MonteCarloCase> cases(static_cast<std::size_t>(n));
  for (MonteCarloCase& c : cases) {
    c.index = r.get_i64();
    r.get_array(c.theta1_ratio);
    r.get_array(c.theta2_ratio);
    c.max_relative_deviation = r.get_double();
    c.converged = r.get_i64() != 0;
    SimulationResult& s = c.simulation;
    get_simulation_outcome(r, s);
    r.get_array(s.theta.theta1);
    r.get_array(s.theta.theta2);
    s.settings = settings;
    TimeSeries& t = s.series;
    r.get_array(t.t);
    for (Eigen::MatrixXd* a : {&t.x, &t.xm, &t.e, &t.u_d, &t.u, &t.v, &t.f}) r.get_array(*a);
    r.get_array(t.clipped);
  }
  if (!r.done()) throw ByteCodecError("trailing bytes after the cases");
  return cases;
}

std::string encode_study(const MonteCarloResult& result) {
  ByteWriter w;
  w.put_i64(result.study_cases);
  w.put_u64(result.seed);
  put_bounds(w, result.box.theta1);
  put_bounds(w, result.box.theta2);
  w.put_double(result.criterion.tail_fraction);
  w.put_double(result.criterion.tolerance);
  const SimulationSettings& g = result.simulation;
  w.put_i64(static_cast<std::int64_t>(g.integrator));
  for (double v : {g.horizon, g.step, g.abs_tol, g.rel_tol, g.min_step, g.record_interval, g.divergence_bound})
    w.put_double(v);
  w.put_i64(g.max_steps);
  return w.take();
}

MonteCarloResult decode_study(std::string_view bytes) {
  ByteReader r(bytes);
  MonteCarloResult result;
  result.study_cases = r.get_i64();
  result.seed = r.get_u64();
  result.box.theta1 = get_bounds(r);
  result.box.theta2 = get_bounds(r);
  result.criterion.tail_fraction = r.get_double();
  result.criterion.tolerance = r.get_double();
  SimulationSettings& g = result.simulation;
  g.integrator = get_enum<Integrator>(r);
  for (double* v : {&g.horizon, &g.step, &g.abs_tol, &g.rel_tol, &g.min_step, &g.record_interval, &g.divergence_bound})
    *v = r.get_double();
  g.max_steps = r.get_i64();
  if (!r.done()) throw ByteCodecError("trailing bytes after the study");
  return result;
}

MonteCarloWork estimate_work(const Scenario& scenario, const MonteCarloOptions& options) {
  MonteCarloWork w;
  const double cases = static_cast<double>(options.range ? options.range->count : options.settings.cases);
  const SimulationSettings& sim = options.simulation;
  w.case_steps = cases * std::ceil(sim.horizon / sim.step);
  if (options.recording == SeriesRecording::Record) {
    const double slice =
        static_cast<double>(options.slice_cases > 0 ? options.slice_cases : stream_chunk_cases(scenario, sim));
    const double held = options.series_sink ? std::min(cases, slice) : cases;
    w.series_bytes = held * case_series_bytes(scenario, sim);
  }
  // Per case kept: the MonteCarloCase with four heap vectors of m doubles (θ1, θ2 and the two
  // ratios); per case of the slice being computed: the drawn SjaParameters, the kernel's
  // BatchCaseResult, two more vectors and the status message.  Each heap block with malloc's
  // 16-byte header, rounded to 16 bytes.
  const auto block = [](double bytes) { return 16.0 * std::ceil((bytes + 8.0) / 16.0); };
  const double m = static_cast<double>(scenario.m());
  const bool recorded_whole = options.recording == SeriesRecording::Record && !options.series_sink;
  const double slice = recorded_whole ? cases
                       : static_cast<double>(options.slice_cases > 0 ? options.slice_cases
                                             : options.series_sink ? stream_chunk_cases(scenario, sim)
                                                                   : kSummarySliceCases);
  w.result_bytes = cases * (static_cast<double>(sizeof(MonteCarloCase)) + 4.0 * block(8.0 * m)) +
                   std::min(cases, slice) * (static_cast<double>(sizeof(SjaParameters) + sizeof(BatchCaseResult)) +
                                             2.0 * block(8.0 * m) + block(80.0));
  return w;
}

FailureProbability MonteCarloResult::failure_probability(const FailureProbabilityOptions& options) const {
  return failure_probability_bound(total - converged, total, options);
}

}  // namespace sjacert
