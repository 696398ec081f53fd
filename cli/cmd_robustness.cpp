// sjacert robustness: the largest sample period and delay of the flight computer (no mathematics here).
#include <fmt/format.h>

#include "analysis/simulation/sampled_robustness.hpp"
#include "cli/common.hpp"
#include "cli/numbers.hpp"
#include "reports/robustness_report.hpp"

namespace sjacert::cli {

namespace {

struct RobustnessCliOptions {
  ScenarioOptions scenario;
  std::int64_t cases = SampledRobustnessOptions{}.cases;
  double period_limit = 0.0, delay_limit = 0.0;
  int bisections = SampledRobustnessOptions{}.bisections;
  int threads = 0;
  bool json = false;
};

}  // namespace

void register_robustness(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "robustness", "The largest sample period and the largest transport delay of the controller (zero-order hold) at "
                    "which every case of a small Monte Carlo set still converges (sampled, by doubling and bisection)");
  auto o = std::make_shared<RobustnessCliOptions>();
  add_scenario_options(*cmd, o->scenario);
  cmd->add_option("--cases", o->cases,
                  fmt::format("Monte Carlo cases of every probe, drawn with montecarlo.seed (default {})", o->cases))
      ->check(integer_in(1, 100'000));
  cmd->add_option("--period-limit", o->period_limit,
                  "Upper end of the sample-period search, s (default: simulation.horizon / 10)")
      ->check(kFinite)
      ->check(CLI::PositiveNumber);
  cmd->add_option("--delay-limit", o->delay_limit, "Upper end of the delay search, s (default: simulation.horizon / 10)")
      ->check(kFinite)
      ->check(CLI::PositiveNumber);
  cmd->add_option("--bisections", o->bisections,
                  fmt::format("Bisections after the bracket is found (default {})", o->bisections))
      ->check(integer_in(0, 60));
  add_threads_option(*cmd, o->threads);
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the summary");
  name_option_flags(*cmd, {{"cases", "--cases"}, {"period_limit", "--period-limit"}, {"delay_limit", "--delay-limit"}, {"bisections", "--bisections"}});
  cmd->callback([o] {
    const Configuration c = load_configuration(o->scenario);
    SampledRobustnessOptions ro;
    ro.monte_carlo = monte_carlo_options(c.run);
    ro.monte_carlo.threads = o->threads;
    ro.cases = o->cases;
    ro.period_limit = o->period_limit;
    ro.delay_limit = o->delay_limit;
    ro.bisections = o->bisections;
    const SampledRobustnessResult r = sampled_robustness(c.scenario, ro);
    if (o->json) fmt::print("{}\n", json_text(robustness_json(c.scenario, r)));
    else fmt::print("{}", robustness_text(c.scenario, r));
    // The configured implementation (sample period and delay) loses a case.
    if (!r.configured_converges()) throw CommandExit{kNegativeVerdict};
  });
}

}  // namespace sjacert::cli
