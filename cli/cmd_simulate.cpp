// sjacert simulate | montecarlo
#include <fmt/format.h>

#include "analysis/batch_simulation.hpp"
#include "analysis/monte_carlo.hpp"
#include "analysis/simulation.hpp"
#include "cli/common.hpp"
#include "model/input_error.hpp"
#include "reports/simulation_figures.hpp"
#include "reports/simulation_report.hpp"

namespace sjacert::cli {

namespace {

struct SimulateCliOptions {
  ScenarioOptions scenario;
  OutputOptions out;
  bool json = false;
  std::optional<std::int64_t> replay_case;
  std::optional<std::uint64_t> seed;
  std::optional<double> deviation;
};

struct MonteCarloCliOptions {
  ScenarioOptions scenario;
  OutputOptions out;
  bool json = false;
  bool per_case_csv = false;
  bool fail_on_diverge = false;
  std::optional<std::int64_t> cases;
  std::optional<double> deviation;
  std::optional<std::uint64_t> seed;
  MonteCarloOptions run;  ///< threads bound directly
};

CLI::Option* add_deviation_option(CLI::App& cmd, std::optional<double>& deviation, const std::string& help) {
  return cmd.add_option("--deviation", deviation, help)->check(CLI::Range(0.0, 1.0))->check(kFinite)->check(
      [](const std::string& text) { return std::stod(text) < 1.0 ? std::string() : "must be below 1 (100 %)"; });
}

/// The symmetric box ±d for θ1 and θ2 of every array.
DeviationBox symmetric_box(const Scenario& s, double d) {
  const RelativeBounds b = RelativeBounds::symmetric(Eigen::VectorXd::Constant(s.m(), d));
  return {b, b};
}

}  // namespace

void register_simulate(CLI::App& app) {
  auto* cmd = app.add_subcommand("simulate", "Simulate the closed loop for the scenario's true parameters");
  auto o = std::make_shared<SimulateCliOptions>();
  add_scenario_options(*cmd, o->scenario);
  add_output_options(*cmd, o->out, "the CSV time series and SVG figures");
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the table");
  auto* replay = cmd->add_option("--case", o->replay_case,
                                 "Replay Monte Carlo case K (with the same --seed and --deviation as the study)")
                     ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", o->seed, "Seed of the study to replay (default: the configuration's)")->needs(replay);
  add_deviation_option(*cmd, o->deviation, "Deviation bound of the study to replay (default: the scenario's box)")
      ->needs(replay);
  cmd->callback([o] {
    check_output_target(o->out);
    const Configuration c = load_configuration(o->scenario);
    const Scenario& s = c.scenario;
    SimulationOptions so;
    so.settings = c.run.simulation;
    so.tail_fraction = c.run.montecarlo.criterion.tail_fraction;
    so.recording = o->out.requested() ? SeriesRecording::Record : SeriesRecording::Off;
    check_step(s, so.settings, o->out.force);
    SjaParameters theta = s.theta_true;
    if (o->replay_case) {
      const DeviationBox box = o->deviation ? symmetric_box(s, *o->deviation) : scenario_deviation_box(s);
      theta = draw_case(s, box, o->seed.value_or(c.run.montecarlo.seed), static_cast<std::uint64_t>(*o->replay_case));
    }
    // Without a time series a fixed-step run goes through the batched kernel (a batch of one),
    // so that a replayed Monte Carlo case gives that case's numbers bit for bit.
    SimulationResult r;
    if (so.recording == SeriesRecording::Off && so.settings.integrator == Integrator::Rk4) {
      BatchSimulationOptions bo;
      bo.simulation = so.settings;
      bo.tail_fraction = so.tail_fraction;
      r = simulate_batched(s, theta, bo);
    } else {
      r = simulate(s, theta, so);
    }
    if (o->out.requested()) {
      OutputFiles files{{"simulation.csv", time_series_csv(r.series)}};
      for (auto& figure : simulation_figures(s, r)) files.push_back(std::move(figure));
      write_outputs(o->out, files);
    }
    if (o->json) fmt::print("{}\n", json_text(simulation_json(s, r)));
    else fmt::print("{}", simulation_text(s, r));
  });
}

void register_montecarlo(CLI::App& app) {
  auto* cmd = app.add_subcommand("montecarlo",
                                 "Monte Carlo over the uncertain SJA parameters (the paper's 20-case study)");
  auto o = std::make_shared<MonteCarloCliOptions>();
  add_scenario_options(*cmd, o->scenario);
  cmd->add_option("--cases", o->cases, "Number of cases (default: the configuration's montecarlo.cases)")
      ->check(CLI::Range(std::int64_t{1}, MonteCarloSettings::kMaxCases));
  add_deviation_option(*cmd, o->deviation,
                       "Relative deviation bound for theta1 and theta2, e.g. 0.357 (default: the scenario's box)");
  cmd->add_option("--seed", o->seed, "Seed; case k draws from the stream (seed, k) only (default: the configuration's)");
  add_threads_option(*cmd, o->run.threads);
  add_output_options(*cmd, o->out, "montecarlo_cases.csv and the SVG figures");
  cmd->add_flag("--per-case-csv", o->per_case_csv, "With --out, also one case_NNN.csv time series per case");
  cmd->add_flag("--fail-on-diverge", o->fail_on_diverge, "Exit 1 when a case diverges or does not converge");
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the table");
  cmd->callback([o] {
    if (o->per_case_csv && !o->out.requested()) throw InputError("--per-case-csv", "needs --out");
    check_output_target(o->out);
    const Configuration c = load_configuration(o->scenario);
    const Scenario& s = c.scenario;
    MonteCarloOptions mo = monte_carlo_options(c.run);
    mo.threads = o->run.threads;
    if (o->cases) mo.settings.cases = *o->cases;
    if (o->seed) mo.settings.seed = *o->seed;
    if (o->deviation) mo.box = symmetric_box(s, *o->deviation);
    mo.recording = o->out.requested() ? SeriesRecording::Record : SeriesRecording::Off;
    check_step(s, mo.simulation, o->out.force);
    const MonteCarloWork work = estimate_work(s, mo);
    if (work.series_bytes > kMaxSeriesBytes)
      throw InputError("--out", fmt::format("{} cases would keep {:.3g} GB of time series in memory for the figures "
                                            "(at most {:.3g} GB): use fewer cases, a larger "
                                            "simulation.record_interval, or no --out",
                                            mo.settings.cases, work.series_bytes / 1e9, kMaxSeriesBytes / 1e9));
    if (work.case_steps > kLargeStudyCaseSteps)
      fmt::print(stderr, "montecarlo: a large study: {} cases, about {:.3g} integration steps in all\n",
                 mo.settings.cases, work.case_steps);
    Progress progress("montecarlo", progress_display(o->json));
    mo.progress = [&progress](std::int64_t done, std::int64_t total) { progress(done, total); };
    const MonteCarloResult r = run_monte_carlo(s, mo);
    if (o->out.requested()) {
      OutputFiles files{{"montecarlo_cases.csv", monte_carlo_cases_csv(r)}};
      if (o->per_case_csv)
        for (const MonteCarloCase& k : r.cases)
          files.emplace_back(fmt::format("case_{:03d}.csv", k.index), time_series_csv(k.simulation.series));
      for (auto& figure : monte_carlo_figures(s, r)) files.push_back(std::move(figure));
      write_outputs(o->out, files);
    }
    if (o->json) fmt::print("{}\n", json_text(monte_carlo_json(s, r)));
    else fmt::print("{}", monte_carlo_text(s, r));
    if (o->fail_on_diverge && r.converged < r.total) throw CommandExit{kNegativeVerdict};
  });
}

}  // namespace sjacert::cli
