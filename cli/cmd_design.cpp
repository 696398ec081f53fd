// sjacert design: state orderings and allocations that enlarge p*.
#include <fmt/format.h>

#include "analysis/design.hpp"
#include "cli/common.hpp"
#include "model/input_error.hpp"
#include "reports/envelope_report.hpp"

namespace sjacert::cli {

namespace {
struct DesignCliOptions {
  ScenarioOptions scenario;
  bool orderings = false;
  bool allocation = false;
  bool no_validate = false;
  int cases = 20;
  long long seed = 1;
  int evaluations = 600;
  int threads = 0;
  bool json = false;
};
}  // namespace

void register_design(CLI::App& app) {
  auto* cmd = app.add_subcommand("design", "p* for every state ordering and for an optimized allocation K");
  auto o = std::make_shared<DesignCliOptions>();
  add_scenario_options(*cmd, o->scenario);
  cmd->add_flag("--orderings", o->orderings, "Analyse every ordering of the states (default: both searches)");
  cmd->add_flag("--allocation", o->allocation, "Optimize K = pinv(B_hat) + N Z (default: both searches)");
  cmd->add_flag("--no-validate", o->no_validate, "Skip the Monte Carlo validation of the best design");
  cmd->add_option("--cases", o->cases, "Monte Carlo cases of the validation")->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the validation and of stochastic optimizers")->capture_default_str();
  cmd->add_option("--evaluations", o->evaluations, "Global optimizer budget of the allocation search")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Worker threads (0 = every core)");
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the table");
  cmd->callback([o] {
    const Scenario s = load_scenario(o->scenario);
    if (o->cases < 1) throw InputError("--cases", "must be at least 1");
    if (o->seed < 0) throw InputError("--seed", "must be non-negative");
    if (o->evaluations < 1) throw InputError("--evaluations", "must be at least 1");
    if (o->threads < 0) throw InputError("--threads", "must be non-negative");
    DesignOptions d;
    const bool both = !o->orderings && !o->allocation;
    d.orderings = both || o->orderings;
    d.allocation = both || o->allocation;
    d.validate = !o->no_validate;
    d.validation_cases = o->cases;
    d.seed = static_cast<std::uint64_t>(o->seed);
    d.optimizer.global_max_evaluations = o->evaluations;
    d.threads = o->threads;
    Progress progress("design", !o->json);
    d.progress = [&progress](int done, int total) { progress(done, total); };
    const DesignResult r = design(s, d);
    if (o->json) fmt::print("{}\n", design_json(s, r).dump(2));
    else fmt::print("{}", design_text(s, r));
  });
}

}  // namespace sjacert::cli
