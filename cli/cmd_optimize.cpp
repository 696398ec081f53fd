// sjacert optimize: gains optimized on training cases, validated on held-out cases (issue 9).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include <fmt/format.h>

#include "analysis/optimization/gain_optimization.hpp"
#include "cli/common.hpp"
#include "model/enum_names.hpp"
#include "model/input_error.hpp"
#include "reports/gain_optimization_report.hpp"
#include "solvers/distributed.hpp"

namespace sjacert::cli {

namespace {

struct OptimizeCliOptions {
  ScenarioOptions scenario;
  OutputOptions out;
  bool allow_unstable_step = false;
  bool json = false;
  GainOptimizationOptions run;  ///< --budget, --seed and --threads bind to its fields
  std::optional<std::int64_t> train_cases;
  std::optional<std::int64_t> validate_cases;
  std::optional<std::uint64_t> validate_seed;
  std::optional<double> deviation;
  std::optional<std::string> algorithm;
};

/// "GLOBAL+LOCAL", or one stage alone ("cobyla": no global stage; "isres": no polish).
std::optional<std::pair<GlobalAlgorithm, LocalAlgorithm>> algorithm_pair(const std::string& text) {
  const auto plus = text.find('+');
  if (plus != std::string::npos) {
    const auto g = enum_from_string<GlobalAlgorithm>(text.substr(0, plus));
    const auto l = enum_from_string<LocalAlgorithm>(text.substr(plus + 1));
    if (g && l) return std::pair{*g, *l};
  } else if (text != "none") {
    if (const auto g = enum_from_string<GlobalAlgorithm>(text)) return std::pair{*g, LocalAlgorithm::None};
    if (const auto l = enum_from_string<LocalAlgorithm>(text)) return std::pair{GlobalAlgorithm::None, *l};
  }
  return std::nullopt;
}

std::string seeded_algorithms() {
  return fmt::format("{}, {}", to_string(GlobalAlgorithm::Crs2), to_string(GlobalAlgorithm::Isres));
}

std::string algorithm_error(const std::string& text) {
  return fmt::format("'{}' is not GLOBAL+LOCAL or one stage alone (GLOBAL: {}; LOCAL: {})", text,
                     enum_choices<GlobalAlgorithm>(), enum_choices<LocalAlgorithm>());
}

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// The estimate before the search (always, on stderr) and a progress line (on a terminal).
class OptimizeProgress {
 public:
  OptimizeProgress(const GainOptimizationOptions& o, ProgressDisplay display)
      : budget_(o.budget),
        train_(o.problem.train_cases),
        validate_(o.problem.validate_cases),
        live_(display == ProgressDisplay::Terminal && isatty(STDERR_FILENO)),
        start_(now_seconds()) {}

  void operator()(const GainOptimizationProgress& p) {
    const double elapsed = now_seconds() - start_;
    if (process_rank() != 0) return;  // under MPI rank 0 alone reports
    if (p.stage == GainOptimizationStage::Start) {
      per_evaluation_ = elapsed;
    } else if (p.stage == GainOptimizationStage::Certificate) {
      std::fprintf(stderr,
                   "optimize: one evaluation (%lld training cases) took %.2f s and the start's certificate (p* "
                   "included) %.2f s; the budget of %d evaluations, the validation (2 x %lld cases)%s will take "
                   "about %.0f s\n",
                   static_cast<long long>(train_), per_evaluation_, p.certificate_seconds, budget_,
                   static_cast<long long>(validate_), p.certificate_repeated ? " and the best's certificate" : "",
                   estimated_seconds_left(p, per_evaluation_, per_evaluation_ + p.evaluation_certificate_seconds,
                                          train_, validate_));
      search_start_ = now_seconds();
    } else if (p.stage == GainOptimizationStage::Search && live_) {
      const int done = std::max(1, p.evaluations - 1);
      const double rate = (now_seconds() - search_start_) / done;
      const double left = estimated_seconds_left(p, per_evaluation_, rate, train_, validate_);
      std::fprintf(stderr, "\roptimize %d/%d  best cost %.5g  worst violation %.3g  ~%.0f s left   ", p.evaluations,
                   budget_, p.best_cost, p.best_violation, left);
    } else if (p.stage == GainOptimizationStage::Validation && live_) {
      std::fprintf(stderr, "\roptimize: validation %d/2 done%40s", p.validation_done, "");
      if (p.validation_done == 2) std::fprintf(stderr, "\n");
    }
    std::fflush(stderr);
  }

 private:
  int budget_;
  std::int64_t train_, validate_;
  bool live_;
  double start_, search_start_ = 0.0, per_evaluation_ = 0.0;
};

/// The search (budget evaluations of the training set) and the validation (the start and the
/// best on the validation set, both studies held at once).
WorkEstimate optimize_work(const Scenario& s, const GainOptimizationOptions& go) {
  const OptimizeSettings& p = go.problem;
  const MonteCarloWork train = estimate_work(s, case_set_options(s, go, p.train_cases, p.train_seed, p.train_deviation));
  const MonteCarloWork validate =
      estimate_work(s, case_set_options(s, go, p.validate_cases, p.validate_seed, p.validate_deviation));
  const double cores = run_cores(go.threads);
  WorkEstimate w;
  w.seconds = (go.budget * train.case_steps + 2.0 * validate.case_steps) * kCaseStepSeconds / cores;
  w.bytes = std::max(train.result_bytes, 2.0 * validate.result_bytes);
  w.what = fmt::format("{} evaluations x {} training cases and 2 x {} validation cases on {:.0f} cores", go.budget,
                       p.train_cases, p.validate_cases, cores);
  const bool validation = 2.0 * validate.result_bytes > train.result_bytes;
  w.option = validation ? "--validate-cases" : "--train-cases";
  w.reduce = "fewer --train-cases or --validate-cases, or a smaller --budget";
  return w;
}

}  // namespace

void register_optimize(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "optimize", "Optimize k_s, beta, gamma on training Monte Carlo cases and validate on held-out cases");
  auto o = std::make_shared<OptimizeCliOptions>();
  GainOptimizationOptions& g = o->run;
  add_scenario_options(*cmd, o->scenario);
  cmd->add_option("--budget", g.budget,
                  "Objective evaluations, the start included (each simulates the training set); at least 3 with a "
                  "global and a local stage, 2 with one stage")
      ->check(integer_in(2, 10'000'000, "[3 (2 with one stage), 10000000]"))
      ->capture_default_str();
  add_setting_option(*cmd, "--train-cases", "optimize.train_cases", o->train_cases, "Training cases");
  add_setting_option(*cmd, "--validate-cases", "optimize.validate_cases", o->validate_cases, "Validation cases");
  add_setting_option(*cmd, "--validate-seed", "optimize.validate_seed", o->validate_seed,
                     "Seed of the validation set; must differ from optimize.train_seed");
  add_setting_option(*cmd, "--deviation", "optimize.validate_deviation", o->deviation,
                     "Deviation bound of the validation set for theta1 and theta2, e.g. 0.5");
  cmd->add_option("--algorithm", o->algorithm,
                  fmt::format("GLOBAL+LOCAL (default {}+{}), or one stage alone; GLOBAL: {}; LOCAL: {}",
                              to_string(g.global), to_string(g.local), enum_choices<GlobalAlgorithm>(),
                              enum_choices<LocalAlgorithm>()))
      ->check([](const std::string& t) { return algorithm_pair(t) ? std::string() : algorithm_error(t); });
  auto* seed = cmd->add_option("--seed", g.seed, "Seed of NLopt's generator (CRS2, ISRES; the other algorithms are "
                                                "deterministic and refuse it)")
                   ->check(seed_range())
                   ->capture_default_str();
  add_threads_option(*cmd, g.threads);
  add_output_options(*cmd, o->out, "gains.toml, optimize.json, optimize.txt and the SVG figures");
  add_unstable_step_option(*cmd, o->allow_unstable_step);
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the table");
  name_option_flags(*cmd, {{"algorithm", "--algorithm"}, {"budget", "--budget"}});
  cmd->callback([o, seed] {
    check_output_target(o->out);
    const Configuration c = load_configuration(o->scenario);
    const Scenario& s = c.scenario;
    // The start gains; a tuning of the search at an unstable step fails its cases instead.
    check_step(s, c.run.simulation, o->allow_unstable_step);
    GainOptimizationOptions go = gain_optimization_options(c.run);
    go.budget = o->run.budget;
    go.seed = o->run.seed;
    go.threads = o->run.threads;
    if (o->algorithm) {
      const auto pair = algorithm_pair(*o->algorithm);
      if (!pair) throw InputError("--algorithm", algorithm_error(*o->algorithm));
      std::tie(go.global, go.local) = *pair;
    }
    if (seed->count() > 0 && !uses_seed(go.global))
      throw InputError("--seed", fmt::format("{}+{} is deterministic: the seed changes nothing (it seeds {})",
                                             to_string(go.global), to_string(go.local), seeded_algorithms()));
    if (o->train_cases) go.problem.train_cases = *o->train_cases;
    if (o->validate_cases) go.problem.validate_cases = *o->validate_cases;
    if (o->validate_seed) go.problem.validate_seed = *o->validate_seed;
    if (o->deviation) go.problem.validate_deviation = *o->deviation;
    check_work("optimize", optimize_work(s, go));
    OptimizeProgress progress(go, progress_display(o->json));
    go.progress = [&progress](const GainOptimizationProgress& p) { progress(p); };
    const GainOptimizationResult r = optimize_gains(s, go);
    const std::string text = gain_optimization_text(s, r);
    const nlohmann::json json = gain_optimization_json(s, r);
    if (o->out.requested()) {
      OutputFiles files{{"gains.toml", gains_toml(s, r)}, {"optimize.json", json_text(json) + "\n"}, {"optimize.txt", text}};
      for (auto& figure : gain_optimization_figures(s, r)) files.push_back(std::move(figure));
      write_outputs(o->out, files);
    }
    if (o->json) fmt::print("{}\n", json_text(json));
    else fmt::print("{}", text);
    if (r.status == GainOptimizationStatus::Infeasible || r.status == GainOptimizationStatus::WorseOnValidation ||
        r.status == GainOptimizationStatus::CertificateLost)
      throw CommandExit{kNegativeVerdict};
  });
}

}  // namespace sjacert::cli
