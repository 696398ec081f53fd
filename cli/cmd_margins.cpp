// sjacert margins: classical margins of the loop's linear part (no mathematics here).
#include <fmt/format.h>

#include "analysis/simulation/loop_margins.hpp"
#include "cli/common.hpp"
#include "cli/numbers.hpp"
#include "reports/margins_report.hpp"

namespace sjacert::cli {

namespace {

struct MarginsCliOptions {
  ScenarioOptions scenario;
  int frequencies = LoopMarginsOptions{}.frequencies;
  bool json = false;
};

}  // namespace

void register_margins(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "margins", "Gain, phase, delay and disk margins of the loop's linear part broken at the plant input (the sign "
                 "term of mu1 removed), at theta_hat and the corners of the theta1 box");
  auto o = std::make_shared<MarginsCliOptions>();
  add_scenario_options(*cmd, o->scenario);
  cmd->add_option("--frequencies", o->frequencies,
                  fmt::format("Log-spaced frequencies of the response per point (default {})", o->frequencies))
      ->check(integer_in(10, 1'000'000));
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the table");
  name_option_flags(*cmd, {{"frequencies", "--frequencies"}});
  cmd->callback([o] {
    const Configuration c = load_configuration(o->scenario);
    LoopMarginsOptions lo;
    lo.frequencies = o->frequencies;
    const LoopMarginsResult r = loop_margins(c.scenario, lo);
    if (o->json) fmt::print("{}\n", json_text(margins_json(c.scenario, r)));
    else fmt::print("{}", margins_text(c.scenario, r));
    if (r.unstable_points > 0) throw CommandExit{kNegativeVerdict};
  });
}

}  // namespace sjacert::cli
