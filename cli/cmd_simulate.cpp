// sjacert simulate | montecarlo
#include <fmt/format.h>

#include "analysis/monte_carlo.hpp"
#include "analysis/simulation.hpp"
#include "cli/common.hpp"
#include "model/input_error.hpp"
#include "reports/simulation_figures.hpp"
#include "reports/simulation_report.hpp"

namespace sjacert::cli {

namespace {
struct SimulateOptions {
  ScenarioOptions scenario;
  std::string out;
  bool json = false;
  long long replay_case = -1;
  long long seed = -1;
  double deviation = -1.0;
};

/// A relative deviation bound from --deviation, or the scenario's box.
void apply_deviation(const Scenario& s, double deviation, Eigen::VectorXd& d1, Eigen::VectorXd& d2) {
  if (deviation == -1.0) return;
  if (!(deviation >= 0.0 && deviation < 1.0))
    throw InputError("--deviation", "must lie in [0, 1) (a fraction, 0.357 = 35.7 %)");
  d1 = Eigen::VectorXd::Constant(s.m(), deviation);
  d2 = d1;
}

struct MonteCarloCliOptions {
  ScenarioOptions scenario;
  std::string out;
  bool json = false;
  int cases = -1;
  double deviation = -1.0;
  long long seed = -1;
  int threads = 0;
};
}  // namespace

void register_simulate(CLI::App& app) {
  auto* cmd = app.add_subcommand("simulate", "Simulate the closed loop for the scenario's true parameters");
  auto o = std::make_shared<SimulateOptions>();
  add_scenario_options(*cmd, o->scenario);
  cmd->add_option("--out", o->out, "Directory for the CSV time series and SVG figures");
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the table");
  cmd->add_option("--case", o->replay_case,
                  "Replay Monte Carlo case K (with the same --seed and --deviation as the study)");
  cmd->add_option("--seed", o->seed, "Seed of the study to replay (default: the scenario's)");
  cmd->add_option("--deviation", o->deviation, "Deviation bound of the study to replay (default: the scenario's box)");
  cmd->callback([o] {
    const Scenario s = load_scenario(o->scenario);
    SimulationOptions so;
    so.tail_fraction = s.montecarlo.tail_fraction;
    SjaParameters theta = s.theta_true;
    if (o->replay_case != -1) {
      if (o->replay_case < 0) throw InputError("--case", "must be non-negative");
      if (o->seed < -1) throw InputError("--seed", "must be non-negative");
      Eigen::VectorXd d1 = s.uncertainty.theta1_deviation, d2 = s.uncertainty.theta2_deviation;
      apply_deviation(s, o->deviation, d1, d2);
      const std::uint64_t seed = o->seed == -1 ? s.montecarlo.seed : static_cast<std::uint64_t>(o->seed);
      theta = draw_case(s, d1, d2, seed, static_cast<std::uint64_t>(o->replay_case));
    } else if (o->seed != -1 || o->deviation != -1.0) {
      throw InputError("--seed/--deviation", "only meaningful with --case");
    }
    const SimulationResult r = simulate(s, theta, so);
    if (!o->out.empty()) {
      OutputFiles files{{"simulation.csv", time_series_csv(r.series)}};
      for (auto& figure : simulation_figures(s, r)) files.push_back(std::move(figure));
      write_outputs(o->out, files);
    }
    if (o->json) fmt::print("{}\n", simulation_json(s, r).dump(2));
    else fmt::print("{}", simulation_text(s, r));
  });
}

void register_montecarlo(CLI::App& app) {
  auto* cmd = app.add_subcommand("montecarlo",
                                 "Monte Carlo over the uncertain SJA parameters (the paper's 20-case study)");
  auto o = std::make_shared<MonteCarloCliOptions>();
  add_scenario_options(*cmd, o->scenario);
  cmd->add_option("--cases", o->cases, "Number of cases (default: the scenario's, 20 for bantam)");
  cmd->add_option("--deviation", o->deviation,
                  "Relative deviation bound for theta1 and theta2, e.g. 0.357 (default: the scenario's box)");
  cmd->add_option("--seed", o->seed, "Seed; case k draws from (seed, k) only");
  cmd->add_option("--threads", o->threads, "Worker threads (0 = every core)");
  cmd->add_option("--out", o->out, "Directory for CSV files and SVG figures");
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the table");
  cmd->callback([o] {
    const Scenario s = load_scenario(o->scenario);
    MonteCarloOptions mo = monte_carlo_options(s);
    if (o->cases != -1) mo.cases = o->cases;
    if (o->seed != -1) {
      if (o->seed < 0) throw InputError("--seed", "must be non-negative");
      mo.seed = static_cast<std::uint64_t>(o->seed);
    }
    apply_deviation(s, o->deviation, mo.theta1_deviation, mo.theta2_deviation);
    mo.threads = o->threads;
    mo.keep_series = !o->out.empty();
    Progress progress("montecarlo", !o->json);
    mo.progress = [&progress](int done, int total) { progress(done, total); };
    const MonteCarloResult r = run_monte_carlo(s, mo);
    if (!o->out.empty()) {
      OutputFiles files{{"montecarlo_cases.csv", monte_carlo_cases_csv(r)}};
      for (const MonteCarloCase& c : r.cases)
        files.emplace_back(fmt::format("case_{:03d}.csv", c.index), time_series_csv(c.simulation.series));
      for (auto& figure : monte_carlo_figures(s, r)) files.push_back(std::move(figure));
      write_outputs(o->out, files);
    }
    if (o->json) fmt::print("{}\n", monte_carlo_json(s, r).dump(2));
    else fmt::print("{}", monte_carlo_text(s, r));
  });
}

}  // namespace sjacert::cli
