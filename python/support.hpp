#pragma once
// Internal to python/: what every function of the module shares — the result of a command, the
// JSON text as the command line prints it, and the run of a computation with the GIL released.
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

using Files = std::vector<std::pair<std::string, std::string>>;

/// A command's result: its JSON document (as the command's --json prints it) and the files its
/// --out would write.
struct Output {
  std::string json;
  Files files;
};

/// The document as the command line prints it: with the version and commit of the program.
inline std::string json_text(nlohmann::json j) {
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
inline std::string check_step(const Scenario& s, const SimulationSettings& settings, bool allow_unstable_step) {
  const StepStabilityResult r = check_rk4_step(s, settings);
  if (r.status != StepStability::Unstable) return {};
  if (!allow_unstable_step)
    throw InputError(s.source + ": simulation.step", r.message + " (or allow_unstable_step=True to run anyway)");
  return r.message;
}

inline Eigen::VectorXd vector_of(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

template <NamedEnum E>
E parse_enum(const std::string& option, const std::string& text, const char* what) {
  if (auto v = enum_from_string<E>(text)) return *v;
  throw InputError(option, fmt::format("unknown {} '{}' (expected {})", what, text, enum_choices<E>()));
}

inline DeviationBox symmetric_box(const Scenario& s, double d) {
  const RelativeBounds b = RelativeBounds::symmetric(Eigen::VectorXd::Constant(s.m(), d));
  return {b, b};
}

// ---- configurations -------------------------------------------------------------------------

inline Configuration load(const std::vector<std::pair<std::string, std::string>>& layers) {
  std::vector<ConfigurationText> texts;
  for (const auto& [text, source] : layers) texts.push_back({text, source});
  if (texts.empty()) texts.push_back(preset_layer(kDefaultPreset));
  return parse_configuration(texts);
}

}  // namespace sjacert::python
