// sjacert falsify: the worst case found by search (no mathematics here).
#include <fmt/format.h>

#include "analysis/optimization/falsification.hpp"
#include "cli/common.hpp"
#include "cli/numbers.hpp"
#include "model/enum_names.hpp"
#include "model/input_error.hpp"
#include "reports/falsification_report.hpp"
#include "reports/simulation_figures.hpp"

namespace sjacert::cli {

namespace {

struct FalsifyCliOptions {
  ScenarioOptions scenario;
  std::string measure = std::string(to_string(FalsifyMeasure::TailError));
  std::optional<int> budget;
  std::optional<std::uint64_t> seed;
  std::optional<double> gust_factor, initial_error, reference_factor;
  bool allow_unstable_step = false;
  OutputOptions out;
  bool json = false;
};

constexpr const char* kWorstLayer = "falsify_worst.toml";

}  // namespace

void register_falsify(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "falsify", "The worst case found by search: CRS2 then BOBYQA over theta in the box, the gust, the initial error and "
                 "the reference amplitude, maximising one measure of the simulated run (finds cases, proves nothing)");
  auto o = std::make_shared<FalsifyCliOptions>();
  const FalsifyOptions defaults;
  add_scenario_options(*cmd, o->scenario);
  cmd->add_option("--measure", o->measure, fmt::format("What is maximised: {} (default {})", enum_choices<FalsifyMeasure>(),
                                                       to_string(defaults.measure)));
  cmd->add_option("--budget", o->budget, fmt::format("Simulations of the search (default {})", defaults.budget))
      ->check(integer_in(3, 1'000'000));
  add_setting_option(*cmd, "--seed", "montecarlo.seed", o->seed, "Seed of the global search");
  cmd->add_option("--gust-factor", o->gust_factor,
                  fmt::format("Gust amplitude searched in [0, F*U_ds], onset in [0, T/2], H in [H/2, 2H]; 0 keeps the "
                              "configured gust (default {:g}; a scenario without a gust has none)",
                              defaults.gust_factor))
      ->check(kFinite)
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--initial-error", o->initial_error,
                  "Initial state searched in x0 +- R per state, state units (default 0: the configured x0)")
      ->check(kFinite)
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--reference-factor", o->reference_factor,
                  "Reference amplitude searched in [1-a, 1+a] times the configured one (0 <= a < 1; default 0)")
      ->check(kFinite)
      ->check(CLI::NonNegativeNumber)
      ->check(number_below(1.0, "must be below 1"));
  add_unstable_step_option(*cmd, o->allow_unstable_step);
  add_output_options(*cmd, o->out, fmt::format("falsify.json, {} (the replay layer) and the worst case's figures", kWorstLayer));
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the summary");
  name_option_flags(*cmd, {{"budget", "--budget"}, {"gust_factor", "--gust-factor"}, {"initial_error", "--initial-error"}, {"reference_factor", "--reference-factor"}});
  cmd->callback([o] {
    check_output_target(o->out);
    const Configuration c = load_configuration(o->scenario);
    const Scenario& s = c.scenario;
    FalsifyOptions fo = falsify_options(c.run);
    const auto measure = enum_from_string<FalsifyMeasure>(o->measure);
    if (!measure)
      throw InputError("--measure " + o->measure, fmt::format("expected one of {}", enum_choices<FalsifyMeasure>()));
    fo.measure = *measure;
    if (o->budget) fo.budget = *o->budget;
    if (o->seed) fo.seed = *o->seed;
    if (o->gust_factor) fo.gust_factor = *o->gust_factor;
    if (o->initial_error) fo.initial_error = *o->initial_error;
    if (o->reference_factor) fo.reference_factor = *o->reference_factor;
    check_step(s, fo.simulation, o->allow_unstable_step);
    const FalsifyResult r = falsify(s, fo, c.run.montecarlo.criterion);
    const std::string layer = o->out.requested() ? o->out.directory + "/" + kWorstLayer : std::string(kWorstLayer);
    const std::string replay = fmt::format("sjacert simulate{} --config {}{}", scenario_arguments(o->scenario), layer,
                                           o->out.requested() ? "" : " (worst.toml of --json, saved as that file)");
    const nlohmann::json j = falsify_json(s, fo, r, replay);
    if (o->out.requested()) {
      OutputFiles files{{"falsify.json", json_text(j)}, {kWorstLayer, falsify_worst_layer(s, r)}};
      for (auto& f : simulation_figures(r.worst, r.worst_run)) files.push_back(std::move(f));
      write_outputs(o->out, files);
    }
    if (o->json) fmt::print("{}\n", json_text(j));
    else fmt::print("{}", falsify_text(s, fo, r, replay));
    // The search falsified convergence: a case of the searched set that does not converge.
    if (!r.worst_converged) throw CommandExit{kNegativeVerdict};
  });
}

}  // namespace sjacert::cli
