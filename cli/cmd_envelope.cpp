// sjacert envelope: the sweep over the deviation p.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "analysis/box/envelope.hpp"
#include "cli/common.hpp"
#include "model/input_error.hpp"
#include "reports/envelope_report.hpp"

namespace sjacert::cli {

namespace {
struct EnvelopeCliOptions {
  ScenarioOptions scenario;
  EnvelopeOptions sweep;  ///< the flags bind to its fields
  std::optional<int> cases;
  OutputOptions out;
  bool allow_unstable_step = false;
  bool json = false;
};
}  // namespace

void register_envelope(CLI::App& app) {
  auto* cmd = app.add_subcommand("envelope",
                                 "Sweep the deviation p: worst epsilon and beta_required, sampled fractions, p*");
  auto o = std::make_shared<EnvelopeCliOptions>();
  EnvelopeOptions& e = o->sweep;
  add_scenario_options(*cmd, o->scenario);
  cmd->add_option("--max-deviation", e.max_deviation, "Largest p of the sweep (< 1)")
      ->check(kFinite)
      ->check(CLI::Range(0.0, 0.999999))
      ->capture_default_str();
  cmd->add_option("--steps", e.steps, "Levels p = max*k/steps, k = 0..steps")->check(integer_in(1, 10'000))->capture_default_str();
  cmd->add_option("--samples", e.samples, "Uniform parameter samples per level")
      ->check(integer_in(0, 1'000'000'000))
      ->capture_default_str();
  cmd->add_option("--seed", e.seed, "Seed; sample block c uses the stream (seed, c)")
      ->check(seed_range())
      ->capture_default_str();
  add_threads_option(*cmd, e.threads);
  auto* simulate = cmd->add_flag("--simulate", e.simulate, "Also the fraction of converging Monte Carlo simulations per level");
  cmd->add_option("--cases", o->cases, fmt::format("Simulations per level with --simulate (default {})", e.simulation_cases))
      ->check(integer_in(1, 1'000'000))
      ->needs(simulate);
  add_output_options(*cmd, o->out, "envelope.json, envelope.csv and the SVG figures");
  add_unstable_step_option(*cmd, o->allow_unstable_step);
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the table");
  name_option_flags(*cmd, {{"steps", "--steps"}, {"samples", "--samples"}, {"max_deviation", "--max-deviation"}, {"simulation_cases", "--cases"}});
  cmd->callback([o] {
    check_output_target(o->out);
    const Configuration c = load_configuration(o->scenario);
    const Scenario& s = c.scenario;
    const EnvelopeAnalyzer analyzer(s);
    EnvelopeOptions eo = o->sweep;
    if (o->cases) eo.simulation_cases = *o->cases;
    eo.run = c.run;
    if (eo.simulate) check_step(s, eo.run.simulation, o->allow_unstable_step);
    eo.p_star.max_deviation = std::max(eo.p_star.max_deviation, eo.max_deviation);
    {
      // The samples of every level, and the simulations of --simulate; the samples are reduced
      // as they are drawn (nothing per sample is kept).
      const double levels = eo.steps + 1.0, cores = run_cores(eo.threads);
      const double run_steps = std::ceil(eo.run.simulation.horizon / eo.run.simulation.step);
      WorkEstimate w;
      w.seconds = levels * static_cast<double>(eo.samples) * kEnvelopeSampleSeconds / cores +
                  (eo.simulate ? levels * eo.simulation_cases * run_steps * kCaseStepSeconds / cores : 0.0);
      w.what = fmt::format("{} levels x {} samples{} on {:.0f} cores", eo.steps + 1, eo.samples,
                           eo.simulate ? fmt::format(" and {} simulations", eo.simulation_cases) : std::string(), cores);
      w.option = "--samples";
      w.reduce = eo.simulate ? "fewer --samples, --steps or --cases" : "fewer --samples or --steps";
      check_work("envelope", w);
    }
    Progress progress("envelope", progress_display(o->json));
    eo.progress = [&progress](int done, int total) { progress(done, total); };
    const EnvelopeResult r = analyzer.sweep(eo);
    if (o->out.requested()) {
      OutputFiles files{{"envelope.json", json_text(envelope_json(s, r))}, {"envelope.csv", envelope_csv(r)}};
      for (auto& f : envelope_figures(s, r)) files.push_back(std::move(f));
      write_outputs(o->out, files);
    }
    if (o->json) fmt::print("{}\n", json_text(envelope_json(s, r)));
    else fmt::print("{}", envelope_text(s, r));
  });
}

}  // namespace sjacert::cli
