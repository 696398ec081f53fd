// sjacert envelope: the sweep over the deviation p.
#include <fmt/format.h>

#include "analysis/envelope.hpp"
#include "cli/common.hpp"
#include "model/input_error.hpp"
#include "reports/envelope_report.hpp"

namespace sjacert::cli {

namespace {
struct EnvelopeCliOptions {
  ScenarioOptions scenario;
  double max_deviation = 0.6;
  int steps = 12;
  long samples = 100'000;
  long long seed = 1;
  int threads = 0;
  bool simulate = false;
  int cases = 20;
  std::string out;
  bool json = false;
};
}  // namespace

void register_envelope(CLI::App& app) {
  auto* cmd = app.add_subcommand("envelope",
                                 "Sweep the deviation p: worst epsilon and beta_required, sampled fractions, p*");
  auto o = std::make_shared<EnvelopeCliOptions>();
  add_scenario_options(*cmd, o->scenario);
  cmd->add_option("--max-deviation", o->max_deviation, "Largest p of the sweep (< 1)")->capture_default_str();
  cmd->add_option("--steps", o->steps, "Levels p = max*k/steps, k = 0..steps")->capture_default_str();
  cmd->add_option("--samples", o->samples, "Uniform parameter samples per level")->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed; sample i uses the stream of (seed, i)")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Worker threads (0 = every core); results do not depend on it");
  cmd->add_flag("--simulate", o->simulate, "Also the fraction of converging Monte Carlo simulations per level");
  cmd->add_option("--cases", o->cases, "Simulations per level with --simulate")->capture_default_str();
  cmd->add_option("--out", o->out, "Directory for envelope.json, envelope.csv and the SVG figures");
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the table");
  cmd->callback([o] {
    const Scenario s = load_scenario(o->scenario);
    if (!(o->max_deviation >= 0.0 && o->max_deviation < 1.0))
      throw InputError("--max-deviation", fmt::format("{} must lie in [0, 1)", o->max_deviation));
    if (o->steps < 1) throw InputError("--steps", "must be at least 1");
    if (o->samples < 0) throw InputError("--samples", "must be >= 0");
    if (o->seed < 0) throw InputError("--seed", "must be non-negative");
    if (o->threads < 0) throw InputError("--threads", "must be non-negative");
    if (o->cases < 1) throw InputError("--cases", "must be at least 1");
    const EnvelopeAnalyzer analyzer(s);
    EnvelopeOptions eo;
    eo.max_deviation = o->max_deviation;
    eo.steps = o->steps;
    eo.samples = o->samples;
    eo.seed = static_cast<std::uint64_t>(o->seed);
    eo.threads = o->threads;
    eo.simulate = o->simulate;
    eo.simulation_cases = o->cases;
    eo.p_star.max_deviation = std::max(0.95, o->max_deviation);
    Progress progress("envelope", !o->json);
    eo.progress = [&progress](int done, int total) { progress(done, total); };
    const EnvelopeResult r = analyzer.sweep(eo);
    if (!o->out.empty()) {
      OutputFiles files{{"envelope.json", envelope_json(s, r).dump(2)}, {"envelope.csv", envelope_csv(r)}};
      for (auto& f : envelope_figures(s, r)) files.push_back(std::move(f));
      write_outputs(o->out, files);
    }
    if (o->json) fmt::print("{}\n", envelope_json(s, r).dump(2));
    else fmt::print("{}", envelope_text(s, r));
  });
}

}  // namespace sjacert::cli
