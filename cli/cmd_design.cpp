// sjacert design: state orderings and allocations that enlarge p*.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "analysis/box/design.hpp"
#include "cli/common.hpp"
#include "model/input_error.hpp"
#include "model/scenario_io.hpp"
#include "reports/envelope_report.hpp"

namespace sjacert::cli {

namespace {
struct DesignCliOptions {
  ScenarioOptions scenario;
  DesignOptions design;  ///< the flags bind to its fields
  bool orderings = false;
  bool allocation = false;
  bool no_validate = false;
  std::optional<int> cases;
  OutputOptions out;
  bool allow_unstable_step = false;
  bool json = false;
};
}  // namespace

void register_design(CLI::App& app) {
  auto* cmd = app.add_subcommand("design", "p* for every state ordering and for an optimized allocation K");
  auto o = std::make_shared<DesignCliOptions>();
  DesignOptions& d = o->design;
  add_scenario_options(*cmd, o->scenario);
  cmd->add_flag("--orderings", o->orderings, "Analyse every ordering of the states (default: both searches)");
  cmd->add_flag("--allocation", o->allocation, "Optimize K = pinv(B_hat) + N Z (default: both searches)");
  auto* no_validate = cmd->add_flag("--no-validate", o->no_validate, "Skip the Monte Carlo validation of the best design");
  cmd->add_option("--cases", o->cases, fmt::format("Monte Carlo cases of the validation (default {})", d.validation_cases))
      ->check(integer_in(1, 1'000'000))
      ->excludes(no_validate);
  // The allocation search (DIRECT-L, then Nelder-Mead) is deterministic: the seed is the validation's.
  cmd->add_option("--seed", d.seed, "Seed of the Monte Carlo validation")
      ->check(seed_range())
      ->excludes(no_validate)
      ->capture_default_str();
  auto* evaluations =
      cmd->add_option("--evaluations", d.optimizer.global_max_evaluations, "Global optimizer budget of the allocation search")
      ->check(integer_in(1, 10'000'000))
      ->capture_default_str();
  cmd->add_option("--max-proofs", d.max_ordering_proofs,
                  "Budget of rigorous p* computations for the orderings, proven in decreasing order of their vertex "
                  "bound until none left can beat the best")
      ->check(integer_in(1, 1'000'000))
      ->capture_default_str();
  add_threads_option(*cmd, d.threads);
  add_output_options(*cmd, o->out,
                     "scenario.toml (the complete configuration of the best design: its state order and K) and "
                     "design.json");
  add_unstable_step_option(*cmd, o->allow_unstable_step);
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the table");
  name_option_flags(*cmd, {{"max_ordering_proofs", "--max-proofs"}, {"validation_cases", "--cases"}});
  cmd->callback([o, evaluations] {
    if (evaluations->count() > 0 && o->orderings && !o->allocation)
      throw InputError("--evaluations", "only with the allocation search (--allocation, or neither flag): --orderings "
                                        "alone makes no evaluations");
    check_output_target(o->out);
    const Configuration c = load_configuration(o->scenario);
    const Scenario& s = c.scenario;
    DesignOptions d = o->design;
    const bool both = !o->orderings && !o->allocation;
    d.orderings = both || o->orderings;
    d.allocation = both || o->allocation;
    d.validate = !o->no_validate;
    if (o->cases) d.validation_cases = *o->cases;
    d.run = c.run;
    if (d.validate) check_step(s, d.run.simulation, o->allow_unstable_step);
    {
      // The allocation search evaluates one vertex p* after another (serial); the validation
      // is a Monte Carlo study.
      const double run_steps = std::ceil(d.run.simulation.horizon / d.run.simulation.step);
      WorkEstimate w;
      w.seconds = (d.allocation ? (d.optimizer.global_max_evaluations + d.optimizer.local_max_evaluations) *
                                      kDesignEvaluationSeconds
                                : 0.0) +
                  (d.validate ? d.validation_cases * run_steps * kCaseStepSeconds / run_cores(d.threads) : 0.0);
      w.what = fmt::format("{} allocation-search evaluations{}",
                           d.allocation ? d.optimizer.global_max_evaluations + d.optimizer.local_max_evaluations : 0,
                           d.validate ? fmt::format(" and {} validation cases", d.validation_cases) : std::string());
      w.option = "--evaluations";
      w.reduce = "fewer --evaluations (or --orderings alone)";
      check_work("design", w);
    }
    Progress progress("design", progress_display(o->json));
    d.progress = [&progress](int done, int total) { progress(done, total); };
    const DesignResult r = design(s, d);
    if (o->out.requested())
      write_outputs(o->out, {{"scenario.toml", configuration_to_toml(design_configuration(c, r))},
                             {"design.json", json_text(design_json(s, r))}});
    if (o->json) fmt::print("{}\n", json_text(design_json(s, r)));
    else fmt::print("{}", design_text(s, r));
  });
}

}  // namespace sjacert::cli
