// sjacert._core: the library's commands as Python functions (no mathematics here).
//
// Each function wires the library exactly as the command of the same name does (cli/cmd_*.cpp)
// and returns the JSON document that the command's --json prints, as text; the Python package
// (python/sjacert/__init__.py) turns it into result objects and NumPy arrays.  Output files
// are returned as (relative path, content) pairs for the package to write.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <ctime>
#include <exception>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analysis/box/design.hpp"
#include "analysis/box/envelope.hpp"
#include "analysis/certificate/certification.hpp"
#include "analysis/certificate/parameter_point.hpp"
#include "analysis/identification/bench_identification.hpp"
#include "analysis/identification/flight_identification.hpp"
#include "analysis/identification/identified_box.hpp"
#include "analysis/optimization/gain_optimization.hpp"
#include "analysis/region/region_sweep.hpp"
#include "analysis/review/review.hpp"
#include "analysis/simulation/batch_simulation.hpp"
#include "analysis/simulation/failure_demonstration.hpp"
#include "analysis/simulation/monte_carlo.hpp"
#include "analysis/simulation/simulation.hpp"
#include "analysis/simulation/step_stability.hpp"
#include "model/bench_data.hpp"
#include "model/enum_names.hpp"
#include "model/flight_log.hpp"
#include "model/input_error.hpp"
#include "model/presets.hpp"
#include "model/scenario_io.hpp"
#include "reports/certificate.hpp"
#include "reports/certification_report.hpp"
#include "reports/envelope_report.hpp"
#include "reports/falsification_report.hpp"
#include "reports/margins_report.hpp"
#include "reports/robustness_report.hpp"
#include "analysis/simulation/sampled_robustness.hpp"
#include "reports/gain_optimization_report.hpp"
#include "reports/identification_report.hpp"
#include "reports/region_report.hpp"
#include "reports/review_report.hpp"
#include "reports/simulation_figures.hpp"
#include "reports/simulation_report.hpp"
#include "reports/version.hpp"
#include "solvers/distributed.hpp"

namespace py = pybind11;

namespace sjacert::python {

namespace {

using Files = std::vector<std::pair<std::string, std::string>>;

/// A command's result: its JSON document (as the command's --json prints it) and the files its
/// --out would write.
struct Output {
  std::string json;
  Files files;
};

/// The document as the command line prints it: with the version and commit of the program.
std::string json_text(nlohmann::json j) {
  if (j.is_object()) j["sjacert"] = {{"version", kVersion}, {"commit", kGitCommit}};
  return j.dump(2);
}

/// Progress of a running call, written by the computation (any thread), read by the caller.
struct Progress {
  std::atomic<double> done{0.0};
  std::atomic<double> total{0.0};
  void operator()(double d, double t) {
    total.store(t);
    done.store(d);
  }
};

/// Runs `work` on a thread of its own while the calling (Python) thread, with the GIL released,
/// waits for it: every kPoll it checks for signals (Ctrl-C raises KeyboardInterrupt at once) and
/// reports progress to `callback(done, total)` from the calling thread.  The library has no
/// cancellation point, so an interrupted computation is abandoned: its thread owns copies of its
/// inputs, finishes in the background and its result is dropped.
template <class R>
R run_released(std::function<R(Progress&)> work, const py::object& callback) {
  constexpr auto kPoll = std::chrono::milliseconds(50);
  struct Shared {
    std::mutex mutex;
    std::condition_variable finished_cv;
    bool finished = false;
    std::optional<R> result;
    std::exception_ptr error;
    Progress progress;
  };
  auto shared = std::make_shared<Shared>();
  std::thread worker([shared, work = std::move(work)] {
    std::optional<R> result;
    std::exception_ptr error;
    try {
      result.emplace(work(shared->progress));
    } catch (...) {
      error = std::current_exception();
    }
    const std::lock_guard<std::mutex> lock(shared->mutex);
    shared->result = std::move(result);
    shared->error = error;
    shared->finished = true;
    shared->finished_cv.notify_all();
  });
  double shown = -1.0;
  auto report = [&] {
    if (callback.is_none()) return;
    const double done = shared->progress.done.load(), total = shared->progress.total.load();
    if (total <= 0.0 || done == shown) return;
    shown = done;
    callback(done, total);
  };
  for (;;) {
    bool finished = false;
    {
      py::gil_scoped_release release;
      std::unique_lock<std::mutex> lock(shared->mutex);
      finished = shared->finished_cv.wait_for(lock, kPoll, [&] { return shared->finished; });
    }
    if (finished) break;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      report();
    } catch (...) {
      worker.detach();
      throw;
    }
  }
  worker.join();
  if (shared->error) std::rethrow_exception(shared->error);
  report();
  return std::move(*shared->result);
}

/// The check before a fixed-step run (as the command line's): a step outside RK4's stability
/// region is bad input unless allowed; allowed, its message is returned for a warning.
std::string check_step(const Scenario& s, const SimulationSettings& settings, bool allow_unstable_step) {
  const StepStabilityResult r = check_rk4_step(s, settings);
  if (r.status != StepStability::Unstable) return {};
  if (!allow_unstable_step)
    throw InputError(s.source + ": simulation.step", r.message + " (or allow_unstable_step=True to run anyway)");
  return r.message;
}

Eigen::VectorXd vector_of(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

template <NamedEnum E>
E parse_enum(const std::string& option, const std::string& text, const char* what) {
  if (auto v = enum_from_string<E>(text)) return *v;
  throw InputError(option, fmt::format("unknown {} '{}' (expected {})", what, text, enum_choices<E>()));
}

DeviationBox symmetric_box(const Scenario& s, double d) {
  const RelativeBounds b = RelativeBounds::symmetric(Eigen::VectorXd::Constant(s.m(), d));
  return {b, b};
}

// ---- configurations -------------------------------------------------------------------------

Configuration load(const std::vector<std::pair<std::string, std::string>>& layers) {
  std::vector<ConfigurationText> texts;
  for (const auto& [text, source] : layers) texts.push_back({text, source});
  if (texts.empty()) texts.push_back(preset_layer(kDefaultPreset));
  return parse_configuration(texts);
}

// ---- commands -------------------------------------------------------------------------------

struct SimulateOutput {
  std::string json;
  TimeSeries series;
  std::string warning;
};

SimulateOutput run_simulate(const Configuration& c, bool record, bool allow_unstable_step,
                            std::optional<std::int64_t> replay_case, std::optional<std::uint64_t> seed,
                            std::optional<double> deviation, const py::object& progress) {
  if ((seed || deviation) && !replay_case) throw InputError(seed ? "seed" : "deviation", "needs case (a replay)");
  if (replay_case && *replay_case < 0) throw InputError("case", fmt::format("{} is negative", *replay_case));
  if (deviation && !(*deviation >= 0.0 && *deviation < 1.0))
    throw InputError("deviation", fmt::format("{} must lie in [0, 1)", *deviation));
  const Scenario& s = c.scenario;
  SimulationOptions so;
  so.settings = c.run.simulation;
  so.tail_fraction = c.run.montecarlo.criterion.tail_fraction;
  so.recording = record ? SeriesRecording::Record : SeriesRecording::Off;
  const std::string warning = check_step(s, so.settings, allow_unstable_step);
  return run_released<SimulateOutput>(
      [c, so, warning, replay_case, seed, deviation](Progress&) {
        const Scenario& s = c.scenario;
        SjaParameters theta = s.theta_true;
        nlohmann::json replay;
        if (replay_case) {
          const DeviationBox box = deviation ? symmetric_box(s, *deviation) : scenario_deviation_box(s);
          const std::uint64_t study_seed = seed.value_or(c.run.montecarlo.seed);
          theta = draw_case(s, box, study_seed, static_cast<std::uint64_t>(*replay_case));
          const std::string box_text =
              deviation ? fmt::format("--deviation {}", *deviation) : "the box of the configuration's [uncertainty]";
          replay = {{"case", *replay_case},
                    {"seed", study_seed},
                    {"deviation", deviation ? nlohmann::json(*deviation) : nlohmann::json(nullptr)},
                    {"configuration", s.source},
                    {"message", fmt::format("replay of Monte Carlo case {} of the study of seed {}{} over {}, "
                                            "configuration {}",
                                            *replay_case, study_seed, seed ? "" : " (the configuration's)", box_text,
                                            s.source)}};
        }
        // As `simulate` runs a case (the batched kernel for a replayed Monte Carlo case).
        const SimulationResult r = simulate_case(s, theta, so);
        nlohmann::json j = simulation_json(s, r);
        if (!replay.is_null()) j["replay"] = replay;
        return SimulateOutput{json_text(j), std::move(r.series), warning};
      },
      progress);
}

Output run_monte_carlo_command(const Configuration& c, std::optional<std::int64_t> cases,
                               std::optional<std::uint64_t> seed, std::optional<double> deviation, int threads,
                               bool allow_unstable_step, std::optional<double> target_pfail,
                               std::optional<double> confidence, bool figures, const py::object& progress) {
  if (target_pfail && cases) throw InputError("cases", "not with target_pfail (the target decides the cases)");
  if (confidence && !target_pfail) throw InputError("confidence", "needs target_pfail");
  if (cases && (*cases < 1 || *cases > MonteCarloSettings::kMaxCases))
    throw InputError("cases", fmt::format("{} must lie in [1, {}]", *cases, MonteCarloSettings::kMaxCases));
  if (deviation && !(*deviation >= 0.0 && *deviation < 1.0))
    throw InputError("deviation", fmt::format("{} must lie in [0, 1)", *deviation));
  if (threads < 0) throw InputError("threads", fmt::format("{} is negative (0: every core)", threads));
  const Scenario& s = c.scenario;
  MonteCarloOptions mo = monte_carlo_options(c.run);
  mo.threads = threads;
  if (cases) mo.settings.cases = *cases;
  if (seed) mo.settings.seed = *seed;
  if (deviation) mo.box = symmetric_box(s, *deviation);
  mo.recording = figures ? SeriesRecording::Record : SeriesRecording::Off;
  check_step(s, mo.simulation, allow_unstable_step);
  FailureDemonstrationOptions demo;
  if (target_pfail) {
    demo.target = *target_pfail;
    demo.confidence = confidence.value_or(demo.confidence);
    demo.validate(s);
    mo.settings.cases = cases_to_demonstrate(demo.target, demo.confidence);
  }
  mo.validate(s);
  return run_released<Output>(
      [c, mo, demo, target_pfail, figures](Progress& p) mutable {
        const Scenario& s = c.scenario;
        mo.progress = [&p](std::int64_t done, std::int64_t total) {
          p(static_cast<double>(done), static_cast<double>(total));
        };
        std::optional<FailureDemonstration> demonstration;
        MonteCarloResult r;
        if (target_pfail) {
          demo.monte_carlo = mo;
          demonstration = demonstrate_failure_probability(s, demo);
          r = std::move(demonstration->study);
        } else {
          r = run_monte_carlo(s, mo);
        }
        nlohmann::json j = monte_carlo_json(s, r);
        if (demonstration) j["demonstration"] = failure_demonstration_json(*demonstration);
        Output out{json_text(j), {}};
        if (figures) {
          out.files = {{"montecarlo_cases.csv", monte_carlo_cases_csv(r)}, {"montecarlo.json", out.json + "\n"}};
          for (auto& f : monte_carlo_figures(s, r)) out.files.push_back(std::move(f));
        }
        return out;
      },
      progress);
}

Output run_analyze(const Configuration& c, const std::vector<double>& deviation, const std::vector<double>& theta1,
                   const std::vector<double>& theta2) {
  const Scenario& s = c.scenario;
  if (!deviation.empty() && (!theta1.empty() || !theta2.empty()))
    throw InputError("deviation", "not with theta1 and theta2 (give one point)");
  if (theta1.empty() != theta2.empty()) throw InputError(theta1.empty() ? "theta2" : "theta1", "needs theta1 and theta2");
  SjaParameters theta = nominal_point(s);
  if (!deviation.empty()) {
    theta = point_from_deviation(s, vector_of(deviation), "deviation");
  } else if (!theta1.empty()) {
    theta.theta1 = vector_of(theta1);
    theta.theta2 = vector_of(theta2);
    validate_point(s, theta, "theta1", "theta2");
  }
  return run_released<Output>(
      [c, theta](Progress&) { return Output{json_text(certification_json(c.scenario, certify(c.scenario, theta))), {}}; },
      py::none());
}

Output run_certify(const Configuration& c, std::optional<double> deviation, double tolerance, long max_boxes,
                   const py::object& progress) {
  if (deviation && !(*deviation >= 0.0 && *deviation <= 0.999999))
    throw InputError("deviation", fmt::format("{} must lie in [0, 0.999999]", *deviation));
  if (!(tolerance >= 1e-12 && tolerance <= 0.5))
    throw InputError("tolerance", fmt::format("{} must lie in [1e-12, 0.5]", tolerance));
  if (max_boxes < 1 || max_boxes > 1'000'000'000)
    throw InputError("max_boxes", fmt::format("{} must lie in [1, 1000000000]", max_boxes));
  return run_released<Output>(
      [c, deviation, tolerance, max_boxes](Progress& p) {
        const Scenario& s = c.scenario;
        BoxCertificationOptions bo;
        bo.deviation = deviation;
        bo.p_star.tolerance = tolerance;
        bo.p_star.max_boxes = max_boxes;
        bo.progress = [&p](int done, int total) { p(done, total); };
        return Output{json_text(certify_json(s, certify_box(EnvelopeAnalyzer(s), bo))), {}};
      },
      progress);
}

Output run_envelope(const Configuration& c, std::optional<double> max_deviation, std::optional<int> steps,
                    std::optional<long> samples, std::optional<std::uint64_t> seed, bool simulate_levels,
                    std::optional<int> cases, int threads, bool allow_unstable_step, const py::object& progress) {
  EnvelopeOptions eo;
  if (max_deviation) {
    if (!(*max_deviation > 0.0 && *max_deviation < 1.0))
      throw InputError("max_deviation", fmt::format("{} must lie in (0, 1)", *max_deviation));
    eo.max_deviation = *max_deviation;
  }
  if (steps) {
    if (*steps < 1 || *steps > 10'000) throw InputError("steps", fmt::format("{} must lie in [1, 10000]", *steps));
    eo.steps = *steps;
  }
  if (samples) {
    if (*samples < 1) throw InputError("samples", fmt::format("{} must be positive", *samples));
    eo.samples = *samples;
  }
  if (seed) eo.seed = *seed;
  if (cases && !simulate_levels) throw InputError("cases", "needs simulate=True");
  if (cases) {
    if (*cases < 1) throw InputError("cases", fmt::format("{} must be positive", *cases));
    eo.simulation_cases = *cases;
  }
  if (threads < 0) throw InputError("threads", fmt::format("{} is negative (0: every core)", threads));
  eo.simulate = simulate_levels;
  eo.threads = threads;
  eo.run = c.run;
  if (eo.simulate) check_step(c.scenario, eo.run.simulation, allow_unstable_step);
  eo.p_star.max_deviation = std::max(eo.p_star.max_deviation, eo.max_deviation);
  return run_released<Output>(
      [c, eo](Progress& p) mutable {
        const Scenario& s = c.scenario;
        const EnvelopeAnalyzer analyzer(s);
        eo.progress = [&p](int done, int total) { p(done, total); };
        const EnvelopeResult r = analyzer.sweep(eo);
        return Output{json_text(envelope_json(s, r)), {}};
      },
      progress);
}

Output run_design(const Configuration& c, bool orderings, bool allocation, bool validate, std::optional<int> cases,
                  std::optional<std::uint64_t> seed, std::optional<int> evaluations, int threads,
                  bool allow_unstable_step, const py::object& progress) {
  if (!orderings && !allocation) throw InputError("orderings/allocation", "at least one of the two searches");
  if (evaluations && !allocation)
    throw InputError("evaluations", "only with the allocation search: the orderings alone make no evaluations");
  if (cases && !validate) throw InputError("cases", "needs validate=True");
  DesignOptions d;
  d.orderings = orderings;
  d.allocation = allocation;
  d.validate = validate;
  if (cases) {
    if (*cases < 1 || *cases > 1'000'000) throw InputError("cases", fmt::format("{} must lie in [1, 1000000]", *cases));
    d.validation_cases = *cases;
  }
  if (seed) d.seed = *seed;
  if (evaluations) {
    if (*evaluations < 1) throw InputError("evaluations", fmt::format("{} must be positive", *evaluations));
    d.optimizer.global_max_evaluations = *evaluations;
  }
  if (threads < 0) throw InputError("threads", fmt::format("{} is negative (0: every core)", threads));
  d.threads = threads;
  d.run = c.run;
  if (d.validate) check_step(c.scenario, d.run.simulation, allow_unstable_step);
  return run_released<Output>(
      [c, d](Progress& p) mutable {
        const Scenario& s = c.scenario;
        d.progress = [&p](int done, int total) { p(done, total); };
        const DesignResult r = design(s, d);
        Output out{json_text(design_json(s, r)), {}};
        out.files = {{"scenario.toml", configuration_to_toml(design_configuration(c, r))}, {"design.json", out.json}};
        return out;
      },
      progress);
}

Output run_region(const Configuration& c, std::optional<std::tuple<double, double, int>> ks_scale,
                  std::optional<int> axis, std::optional<int> directions, std::optional<double> beta_margin,
                  const std::vector<double>& deviation, int threads, bool basin, const py::object& progress) {
  const Scenario& s = c.scenario;
  RegionSweepOptions ro = region_sweep_options(c.run);
  if (ks_scale) std::tie(ro.scale_min, ro.scale_max, ro.scale_steps) = *ks_scale;
  if (axis) {
    if (*axis < 1 || *axis > s.n()) throw InputError("axis", fmt::format("{} is not a state index (1..{})", *axis, s.n()));
    ro.axis = *axis - 1;
  }
  if (directions && !basin) throw InputError("directions", "not with basin=False (no basin search)");
  if (directions) {
    if (*directions < 1 || *directions > 100'000)
      throw InputError("directions", fmt::format("{} must lie in [1, 100000]", *directions));
    ro.settings.directions = *directions;
  }
  if (beta_margin && !(*beta_margin > 1.0)) throw InputError("beta_margin", fmt::format("{} must be above 1", *beta_margin));
  ro.beta_margin = beta_margin;
  if (!deviation.empty()) ro.deviation = vector_of(deviation);
  if (threads < 0) throw InputError("threads", fmt::format("{} is negative (0: every core)", threads));
  ro.threads = threads;
  ro.basins = basin ? RegionBasins::Simulate : RegionBasins::Skip;
  ro.validate(s);
  return run_released<Output>(
      [c, ro](Progress& p) mutable {
        const Scenario& s = c.scenario;
        ro.progress = [&p](std::int64_t done, std::int64_t total) {
          p(static_cast<double>(done), static_cast<double>(total));
        };
        const RegionSweepResult r = sweep_region(s, ro);
        Output out{json_text(region_json(s, r)), {}};
        out.files = {{"region.json", out.json}, {"region.csv", region_csv(r)}};
        for (auto& f : region_figures(s, r)) out.files.push_back(std::move(f));
        return out;
      },
      progress);
}

Output run_falsify(const Configuration& c, const std::string& measure, std::optional<int> budget,
                   std::optional<std::uint64_t> seed, std::optional<double> gust_factor,
                   std::optional<double> initial_error, std::optional<double> reference_factor,
                   bool allow_unstable_step) {
  const Scenario& s = c.scenario;
  FalsifyOptions fo = falsify_options(c.run);
  const auto m = enum_from_string<FalsifyMeasure>(measure);
  if (!m) throw InputError("measure " + measure, fmt::format("expected one of {}", enum_choices<FalsifyMeasure>()));
  fo.measure = *m;
  if (budget) fo.budget = *budget;
  if (seed) fo.seed = *seed;
  if (gust_factor) fo.gust_factor = *gust_factor;
  if (initial_error) fo.initial_error = *initial_error;
  if (reference_factor) fo.reference_factor = *reference_factor;
  fo.validate(s);
  check_step(s, fo.simulation, allow_unstable_step);
  return run_released<Output>(
      [c, fo](Progress&) {
        const Scenario& s = c.scenario;
        const FalsifyResult r = falsify(s, fo, c.run.montecarlo.criterion);
        const std::string replay =
            "sjacert simulate --config SCENARIO.toml --config falsify_worst.toml (SCENARIO.toml: this scenario's "
            "to_toml(); falsify_worst.toml: worst.toml)";
        Output out{json_text(falsify_json(s, fo, r, replay)), {}};
        out.files = {{"falsify.json", out.json}, {"falsify_worst.toml", falsify_worst_layer(s, r)}};
        for (auto& f : simulation_figures(r.worst, r.worst_run)) out.files.push_back(std::move(f));
        return out;
      },
      py::none());
}

Output run_optimize(const Configuration& c, std::optional<int> budget, std::optional<std::int64_t> train_cases,
                    std::optional<std::int64_t> validate_cases, std::optional<std::uint64_t> validate_seed,
                    std::optional<double> deviation, std::optional<std::string> algorithm, std::optional<std::uint64_t> seed, int threads,
                    bool allow_unstable_step, const py::object& progress) {
  const Scenario& s = c.scenario;
  check_step(s, c.run.simulation, allow_unstable_step);
  GainOptimizationOptions go = gain_optimization_options(c.run);
  if (budget) go.budget = *budget;
  if (seed) go.seed = *seed;
  if (threads < 0) throw InputError("threads", fmt::format("{} is negative (0: every core)", threads));
  go.threads = threads;
  if (algorithm) {
    // GLOBAL+LOCAL, or one stage alone (as the command's --algorithm).
    const auto plus = algorithm->find('+');
    std::optional<GlobalAlgorithm> g;
    std::optional<LocalAlgorithm> l;
    if (plus != std::string::npos) {
      g = enum_from_string<GlobalAlgorithm>(algorithm->substr(0, plus));
      l = enum_from_string<LocalAlgorithm>(algorithm->substr(plus + 1));
    } else if (*algorithm != "none") {
      if ((g = enum_from_string<GlobalAlgorithm>(*algorithm))) l = LocalAlgorithm::None;
      else if ((l = enum_from_string<LocalAlgorithm>(*algorithm))) g = GlobalAlgorithm::None;
    }
    if (!g || !l)
      throw InputError("algorithm", fmt::format("'{}' is not GLOBAL+LOCAL or one stage alone (GLOBAL: {}; LOCAL: {})",
                                                *algorithm, enum_choices<GlobalAlgorithm>(),
                                                enum_choices<LocalAlgorithm>()));
    go.global = *g;
    go.local = *l;
  }
  if (seed && !uses_seed(go.global))
    throw InputError("seed", fmt::format("{}+{} is deterministic: the seed changes nothing (it seeds {}, {})",
                                         to_string(go.global), to_string(go.local), to_string(GlobalAlgorithm::Crs2),
                                         to_string(GlobalAlgorithm::Isres)));
  if (train_cases) go.problem.train_cases = *train_cases;
  if (validate_cases) go.problem.validate_cases = *validate_cases;
  if (validate_seed) go.problem.validate_seed = *validate_seed;
  if (deviation) {
    if (!(*deviation >= 0.0 && *deviation < 1.0))
      throw InputError("deviation", fmt::format("{} must lie in [0, 1)", *deviation));
    go.problem.validate_deviation = *deviation;
  }
  go.validate(s);
  return run_released<Output>(
      [c, go](Progress& p) mutable {
        const Scenario& s = c.scenario;
        const double budget = go.budget;
        go.progress = [&p, budget](const GainOptimizationProgress& g) {
          if (g.stage == GainOptimizationStage::Validation) p(budget + g.validation_done, budget + 2.0);
          else p(std::min<double>(g.evaluations, budget), budget + 2.0);
        };
        const GainOptimizationResult r = optimize_gains(s, go);
        Output out{json_text(gain_optimization_json(s, r)), {}};
        out.files = {{"gains.toml", gains_toml(s, r)},
                     {"optimize.json", out.json + "\n"},
                     {"optimize.txt", gain_optimization_text(s, r)}};
        for (auto& f : gain_optimization_figures(s, r)) out.files.push_back(std::move(f));
        return out;
      },
      progress);
}

struct IdentifyArguments {
  std::string bench, flight;
  std::optional<std::string> loss;
  std::optional<double> loss_scale, level, variance_ratio;
  std::optional<std::string> theta2, gust_scale;
  bool box = false;
};

Output run_identify(const Configuration& c, const IdentifyArguments& a) {
  if (a.bench.empty() == a.flight.empty())
    throw InputError("bench/flight", "give exactly one data source: bench=... or flight=...");
  const bool bench = !a.bench.empty();
  auto reject_unless = [](bool allowed, const char* option, bool given, const char* reason) {
    if (given && !allowed) throw InputError(option, reason);
  };
  reject_unless(bench, "loss", a.loss.has_value(), "only for bench data (the flight fit has no robust loss)");
  reject_unless(bench, "loss_scale", a.loss_scale.has_value(), "only for bench data");
  reject_unless(bench, "variance_ratio", a.variance_ratio.has_value(), "only for bench data");
  reject_unless(!bench, "theta2", a.theta2.has_value(), "only for a flight log");
  reject_unless(!bench, "gust_scale", a.gust_scale.has_value(), "only for a flight log");
  const Scenario& s = c.scenario;
  std::function<IdentificationResult()> fit;
  std::string command;
  if (bench) {
    BenchIdentificationOptions bo;
    if (a.loss) bo.loss = parse_enum<RobustLoss>("loss", *a.loss, "loss");
    if (a.loss_scale) {
      if (bo.loss == RobustLoss::None) throw InputError("loss_scale", "needs loss='huber' or loss='cauchy'");
      if (!(*a.loss_scale > 0.0)) throw InputError("loss_scale", fmt::format("{:g} must be positive", *a.loss_scale));
      bo.loss_scale = *a.loss_scale;
    }
    if (a.level) bo.level = *a.level;
    if (a.variance_ratio) {
      if (!(*a.variance_ratio > 0.0))
        throw InputError("variance_ratio", fmt::format("{:g} must be positive", *a.variance_ratio));
      bo.variance_ratio = *a.variance_ratio;
    }
    const BenchData data = load_bench_csv(a.bench, s.m());
    fit = [data, bo] { return identify_bench(data, bo); };
    command = "identify --bench " + a.bench;
  } else {
    FlightIdentificationOptions fo;
    fo.max_step = c.run.simulation.step;
    fo.max_steps = c.run.simulation.max_steps;
    if (a.level) fo.level = *a.level;
    if (a.theta2) fo.theta2 = parse_enum<FitChoice>("theta2", *a.theta2, "choice");
    if (a.gust_scale) fo.gust_scale = parse_enum<FitChoice>("gust_scale", *a.gust_scale, "choice");
    const FlightLog log = load_flight_csv(a.flight, s.n(), s.m());
    fit = [s, log, fo] { return identify_flight(s, log, fo); };
    command = "identify --flight " + a.flight;
  }
  const bool with_box = a.box;
  return run_released<Output>(
      [c, fit, command, with_box](Progress&) {
        const IdentificationResult r = fit();
        nlohmann::json json = identification_json(r);
        Output out;
        if (with_box) {
          const IdentifiedBox box = identified_box(r, c.scenario, command);
          json["box"] = {{"status", box.status}, {"message", box.message}, {"source", box.uncertainty.source}};
          if (box.status == BoxStatus::Formed) out.files = {{"box.toml", identified_box_toml(box)}};
        }
        out.json = json_text(json);
        return out;
      },
      py::none());
}


Output run_review_command(const Configuration& c, bool quick, const std::vector<std::string>& skip, int threads,
                          bool files, bool allow_unstable_step, const py::object& progress) {
  check_step(c.scenario, c.run.simulation, allow_unstable_step);
  ReviewOptions ro;
  ro.depth = quick ? ReviewDepth::Quick : ReviewDepth::Full;
  for (const std::string& name : skip) {
    const auto stage = enum_from_string<ReviewStage>(name);
    if (!stage)
      throw InputError("skip " + name, fmt::format("not a stage of the review (expected {})", enum_choices<ReviewStage>()));
    ro.skip.insert(*stage);
  }
  if (threads < 0) throw InputError("threads", fmt::format("{} is negative (0: every core)", threads));
  ro.threads = threads;
  return run_released<Output>(
      [c, ro, files](Progress& p) mutable {
        ro.progress = [&p](const ReviewProgress& r) { p(r.stage_index + r.stage_fraction, r.stages); };
        const ReviewResult r = run_review(c, ro);
        ReviewProvenance provenance;
        provenance.argv = process_command_line({"python3"});
        provenance.date = utc_timestamp();
        provenance.processes = process_count();
        const auto rendering = std::chrono::steady_clock::now();
        std::vector<ReviewFigure> figures;
        Files data;
        if (files) {
          figures = review_figures(r);
          data = review_data(r);
        }
        provenance.report_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - rendering).count();
        const nlohmann::json certificate = certificate_json(r, provenance);
        Output out{certificate.dump(2), {}};
        if (files) {
          out.files = {{"report.html", review_html(r, certificate, figures)}, {"certificate.json", out.json + "\n"}};
          for (ReviewFigure& f : figures) out.files.emplace_back(f.file, std::move(f.svg));
          for (auto& d : data) out.files.push_back(std::move(d));
        }
        return out;
      },
      progress);
}

}  // namespace

}  // namespace sjacert::python

PYBIND11_MODULE(_core, m) {
  using namespace sjacert;
  using namespace sjacert::python;
  m.doc() = "sjacert's C++ library (use the sjacert package, not this module)";
  m.attr("version") = std::string(kVersion);
  m.attr("commit") = std::string(kGitCommit);

  static py::exception<InputError> bad_input(m, "BadInput", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      bad_input(e.what());
    } catch (const RankFailure& e) {
      if (e.kind() == RankFailureKind::BadInput) bad_input(e.what());
      else PyErr_SetString(PyExc_RuntimeError, (std::string("internal error: ") + e.what()).c_str());
    }
  });

  m.def("presets", [] {
    std::vector<std::pair<std::string, std::string>> out;
    for (const PresetInfo& p : preset_list()) out.emplace_back(p.name, p.description);
    return out;
  });
  m.def("preset_layer", [](const std::string& name) {
    const ConfigurationText t = preset_layer(name);
    return std::make_pair(t.text, t.source);
  });
  m.def("file_layer", [](const std::string& path) {
    const ConfigurationText t = read_configuration_file(path);
    return std::make_pair(t.text, t.source);
  });

  py::class_<Configuration>(m, "Configuration")
      .def(py::init(&load), py::arg("layers"))
      .def("to_toml", [](const Configuration& c) { return configuration_to_toml(c); })
      .def_property_readonly("warnings", [](const Configuration& c) { return c.warnings; })
      .def_property_readonly("name", [](const Configuration& c) { return c.scenario.name; })
      .def_property_readonly("description", [](const Configuration& c) { return c.scenario.description; })
      .def_property_readonly("source", [](const Configuration& c) { return c.scenario.source; })
      .def_property_readonly("n", [](const Configuration& c) { return c.scenario.n(); })
      .def_property_readonly("m", [](const Configuration& c) { return c.scenario.m(); })
      .def_property_readonly("A", [](const Configuration& c) { return c.scenario.A; })
      .def_property_readonly("B", [](const Configuration& c) { return c.scenario.B; })
      .def_property_readonly("B_hat", [](const Configuration& c) { return c.scenario.B_hat; })
      .def_property_readonly("theta1_hat", [](const Configuration& c) { return c.scenario.theta_hat.theta1; })
      .def_property_readonly("theta2_hat", [](const Configuration& c) { return c.scenario.theta_hat.theta2; })
      .def_property_readonly("theta1_true", [](const Configuration& c) { return c.scenario.theta_true.theta1; })
      .def_property_readonly("theta2_true", [](const Configuration& c) { return c.scenario.theta_true.theta2; })
      .def_property_readonly("k_s", [](const Configuration& c) { return c.scenario.gains.k_s; })
      .def_property_readonly("beta", [](const Configuration& c) { return c.scenario.gains.beta; })
      .def_property_readonly("gamma", [](const Configuration& c) { return c.scenario.gains.gamma; })
      .def_property_readonly("theta1_deviation_minus", [](const Configuration& c) { return c.scenario.uncertainty.theta1.minus; })
      .def_property_readonly("theta1_deviation_plus", [](const Configuration& c) { return c.scenario.uncertainty.theta1.plus; })
      .def_property_readonly("theta2_deviation_minus", [](const Configuration& c) { return c.scenario.uncertainty.theta2.minus; })
      .def_property_readonly("theta2_deviation_plus", [](const Configuration& c) { return c.scenario.uncertainty.theta2.plus; })
      .def_property_readonly("x0", [](const Configuration& c) { return c.scenario.x0; })
      .def_property_readonly("xm0", [](const Configuration& c) { return c.scenario.xm0; });

  m.def(
      "simulate",
      [](const Configuration& c, bool record, bool allow_unstable_step, std::optional<std::int64_t> replay_case,
         std::optional<std::uint64_t> seed, std::optional<double> deviation, const py::object& progress) {
        SimulateOutput r = run_simulate(c, record, allow_unstable_step, replay_case, seed, deviation, progress);
        const TimeSeries& s = r.series;
        py::dict series;
        series["t"] = s.t;
        series["x"] = s.x;
        series["xm"] = s.xm;
        series["e"] = s.e;
        series["u_d"] = s.u_d;
        series["u"] = s.u;
        series["v"] = s.v;
        series["f"] = s.f;
        series["clipped"] = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic>(s.clipped);
        return py::make_tuple(r.json, series, r.warning);
      },
      py::arg("configuration"), py::arg("record"), py::arg("allow_unstable_step"), py::arg("case"), py::arg("seed"),
      py::arg("deviation"), py::arg("progress"));
  auto output = [](const Output& o) {
    py::list files;
    for (const auto& [name, content] : o.files) files.append(py::make_tuple(name, py::bytes(content)));
    return py::make_tuple(o.json, files);
  };
  m.def(
      "monte_carlo",
      [output](const Configuration& c, std::optional<std::int64_t> cases, std::optional<std::uint64_t> seed,
               std::optional<double> deviation, int threads, bool allow_unstable_step,
               std::optional<double> target_pfail, std::optional<double> confidence, bool figures,
               const py::object& progress) {
        return output(run_monte_carlo_command(c, cases, seed, deviation, threads, allow_unstable_step, target_pfail,
                                              confidence, figures, progress));
      },
      py::arg("configuration"), py::arg("cases"), py::arg("seed"), py::arg("deviation"), py::arg("threads"),
      py::arg("allow_unstable_step"), py::arg("target_pfail"), py::arg("confidence"), py::arg("figures"),
      py::arg("progress"));
  m.def(
      "analyze",
      [output](const Configuration& c, const std::vector<double>& deviation, const std::vector<double>& theta1,
               const std::vector<double>& theta2) { return output(run_analyze(c, deviation, theta1, theta2)); },
      py::arg("configuration"), py::arg("deviation"), py::arg("theta1"), py::arg("theta2"));
  m.def(
      "certify",
      [output](const Configuration& c, std::optional<double> deviation, double tolerance, long max_boxes,
               const py::object& progress) { return output(run_certify(c, deviation, tolerance, max_boxes, progress)); },
      py::arg("configuration"), py::arg("deviation"), py::arg("tolerance"), py::arg("max_boxes"), py::arg("progress"));
  m.def(
      "envelope",
      [output](const Configuration& c, std::optional<double> max_deviation, std::optional<int> steps,
               std::optional<long> samples, std::optional<std::uint64_t> seed, bool simulate_levels,
               std::optional<int> cases, int threads, bool allow_unstable_step, const py::object& progress) {
        return output(run_envelope(c, max_deviation, steps, samples, seed, simulate_levels, cases, threads,
                                   allow_unstable_step, progress));
      },
      py::arg("configuration"), py::arg("max_deviation"), py::arg("steps"), py::arg("samples"), py::arg("seed"),
      py::arg("simulate"), py::arg("cases"), py::arg("threads"), py::arg("allow_unstable_step"), py::arg("progress"));
  m.def(
      "design",
      [output](const Configuration& c, bool orderings, bool allocation, bool validate, std::optional<int> cases,
               std::optional<std::uint64_t> seed, std::optional<int> evaluations, int threads, bool allow_unstable_step,
               const py::object& progress) {
        return output(run_design(c, orderings, allocation, validate, cases, seed, evaluations, threads,
                                 allow_unstable_step, progress));
      },
      py::arg("configuration"), py::arg("orderings"), py::arg("allocation"), py::arg("validate"), py::arg("cases"),
      py::arg("seed"), py::arg("evaluations"), py::arg("threads"), py::arg("allow_unstable_step"), py::arg("progress"));
  m.def(
      "region",
      [output](const Configuration& c, std::optional<std::tuple<double, double, int>> ks_scale, std::optional<int> axis,
               std::optional<int> directions, std::optional<double> beta_margin, const std::vector<double>& deviation,
               int threads, bool basin, const py::object& progress) {
        return output(run_region(c, ks_scale, axis, directions, beta_margin, deviation, threads, basin, progress));
      },
      py::arg("configuration"), py::arg("ks_scale"), py::arg("axis"), py::arg("directions"), py::arg("beta_margin"),
      py::arg("deviation"), py::arg("threads"), py::arg("basin"), py::arg("progress"));
  m.def(
      "optimize",
      [output](const Configuration& c, std::optional<int> budget, std::optional<std::int64_t> train_cases,
               std::optional<std::int64_t> validate_cases, std::optional<std::uint64_t> validate_seed,
               std::optional<double> deviation, std::optional<std::string> algorithm,
               std::optional<std::uint64_t> seed, int threads,
               bool allow_unstable_step, const py::object& progress) {
        return output(run_optimize(c, budget, train_cases, validate_cases, validate_seed, deviation, algorithm, seed,
                                   threads, allow_unstable_step, progress));
      },
      py::arg("configuration"), py::arg("budget"), py::arg("train_cases"), py::arg("validate_cases"),
      py::arg("validate_seed"), py::arg("deviation"), py::arg("algorithm"), py::arg("seed"), py::arg("threads"), py::arg("allow_unstable_step"), py::arg("progress"));
  m.def(
      "margins",
      [output](const Configuration& c, std::optional<int> frequencies) {
        LoopMarginsOptions lo;
        if (frequencies) lo.frequencies = *frequencies;
        lo.validate();
        return output(run_released<Output>(
            [c, lo](Progress&) { return Output{json_text(margins_json(c.scenario, loop_margins(c.scenario, lo))), {}}; },
            py::none()));
      },
      py::arg("configuration"), py::arg("frequencies"));
  m.def(
      "robustness",
      [output](const Configuration& c, std::optional<std::int64_t> cases, std::optional<double> period_limit,
               std::optional<double> delay_limit, std::optional<int> bisections, int threads) {
        if (threads < 0) throw InputError("threads", fmt::format("{} is negative (0: every core)", threads));
        SampledRobustnessOptions ro;
        ro.monte_carlo = monte_carlo_options(c.run);
        ro.monte_carlo.threads = threads;
        if (cases) ro.cases = *cases;
        if (period_limit) ro.period_limit = *period_limit;
        if (delay_limit) ro.delay_limit = *delay_limit;
        if (bisections) ro.bisections = *bisections;
        ro.validate(c.scenario);
        return output(run_released<Output>(
            [c, ro](Progress&) { return Output{json_text(robustness_json(c.scenario, sampled_robustness(c.scenario, ro))), {}}; },
            py::none()));
      },
      py::arg("configuration"), py::arg("cases"), py::arg("period_limit"), py::arg("delay_limit"),
      py::arg("bisections"), py::arg("threads"));
  m.def(
      "falsify",
      [output](const Configuration& c, const std::string& measure, std::optional<int> budget,
               std::optional<std::uint64_t> seed, std::optional<double> gust_factor, std::optional<double> initial_error,
               std::optional<double> reference_factor, bool allow_unstable_step) {
        return output(
            run_falsify(c, measure, budget, seed, gust_factor, initial_error, reference_factor, allow_unstable_step));
      },
      py::arg("configuration"), py::arg("measure"), py::arg("budget"), py::arg("seed"), py::arg("gust_factor"),
      py::arg("initial_error"), py::arg("reference_factor"), py::arg("allow_unstable_step"));
  m.def(
      "identify",
      [output](const Configuration& c, const std::string& bench, const std::string& flight,
               std::optional<std::string> loss, std::optional<double> loss_scale, std::optional<double> level,
               std::optional<double> variance_ratio, std::optional<std::string> theta2,
               std::optional<std::string> gust_scale, bool box) {
        return output(run_identify(c, {bench, flight, loss, loss_scale, level, variance_ratio, theta2, gust_scale, box}));
      },
      py::arg("configuration"), py::arg("bench"), py::arg("flight"), py::arg("loss"), py::arg("loss_scale"),
      py::arg("level"), py::arg("variance_ratio"), py::arg("theta2"), py::arg("gust_scale"), py::arg("box"));
  m.def(
      "review",
      [output](const Configuration& c, bool quick, const std::vector<std::string>& skip, int threads, bool files,
               bool allow_unstable_step, const py::object& progress) {
        return output(run_review_command(c, quick, skip, threads, files, allow_unstable_step, progress));
      },
      py::arg("configuration"), py::arg("quick"), py::arg("skip"), py::arg("threads"), py::arg("files"),
      py::arg("allow_unstable_step"), py::arg("progress"));
}
