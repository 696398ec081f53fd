// sjacert region: the attraction region versus k_s (no mathematics here).
#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "analysis/region/region_sweep.hpp"
#include "cli/common.hpp"
#include "model/input_error.hpp"
#include "reports/region_report.hpp"

namespace sjacert::cli {

namespace {

struct RegionCliOptions {
  ScenarioOptions scenario;
  std::optional<std::string> ks_scale;  ///< "a:b:steps"
  std::optional<int> axis;              ///< 1-based
  std::optional<int> directions;
  std::optional<double> beta_margin;
  std::vector<double> deviation;
  int threads = RegionSweepOptions{}.threads;
  bool no_basin = false;
  OutputOptions out;
  bool json = false;
};

/// "a:b:steps" with 0 < a <= b, steps in [1, 10000] (a = b with one step), and b·k_s finite;
/// the same format errors name the option.
void parse_ks_scale(const std::string& text, const Eigen::VectorXd& k_s, RegionSweepOptions& o) {
  const auto c1 = text.find(':'), c2 = c1 == std::string::npos ? c1 : text.find(':', c1 + 1);
  auto bad = [&](const std::string& why) { throw InputError("--ks-scale " + text, why); };
  if (c2 == std::string::npos || text.find(':', c2 + 1) != std::string::npos) bad("expected a:b:steps, e.g. 1:1e6:13");
  std::string why;
  const auto a = parse_number(text.substr(0, c1), &why);
  if (!a) bad("the first scale a: " + why);
  const auto b = parse_number(text.substr(c1 + 1, c2 - c1 - 1), &why);
  if (!b) bad("the last scale b: " + why);
  const auto steps = parse_integer(text.substr(c2 + 1), &why);
  if (!steps) bad("steps: " + why);
  if (!(*a > 0.0)) bad("the first scale a must be positive");
  if (!(*b >= *a)) bad("the last scale b must be at least a");
  if (*steps < 1 || *steps > 10'000) bad(fmt::format("steps = {} must lie in [1, 10000]", *steps));
  if (*steps == 1 && *b != *a)
    bad(fmt::format("one step is the scale a alone: b = {} would change nothing (give {}:{}:1, or steps >= 2)", *b,
                    *a, *a));
  // The scaled gains must be numbers: c·k_s overflows for c near the largest double.
  if (!(*b * k_s.cwiseAbs().maxCoeff() < std::numeric_limits<double>::infinity()))
    bad(fmt::format("the last scale b = {} times k_s (max {}) is not a finite number", *b, k_s.cwiseAbs().maxCoeff()));
  o.scale_min = *a;
  o.scale_max = *b;
  o.scale_steps = static_cast<int>(*steps);
}

/// The certificates of every scale over the box samples, and per scale the reference run and
/// 2 x directions basin searches; the searches of all scales advance together, each scale
/// holding two input tables.  Runs at the configured step (larger gains need smaller steps: a
/// lower bound).
WorkEstimate region_work(const RegionSweepOptions& ro) {
  const double scales = ro.scale_steps, cores = run_cores(ro.threads);
  const double run_steps = std::ceil(ro.simulation.horizon / ro.simulation.step);
  const bool basins = ro.basins == RegionBasins::Simulate;
  const double searches = basins ? 2.0 * ro.settings.directions : 0.0;
  WorkEstimate w;
  w.seconds = (scales * (ro.settings.box_samples + 1.0) * kRegionBoxPointSeconds +
               scales * (1.0 + searches * kRunsPerBasinSearch) * run_steps * kCaseStepSeconds) /
              cores;
  w.bytes = basins ? scales * 2.0 * 1.5 * kInputTableBytesPerStep * run_steps : 0.0;
  w.what = fmt::format("{} scales x {} basin searches of about {:.0f} runs of {:.0f} RK4 steps on {:.0f} cores",
                       ro.scale_steps, searches, kRunsPerBasinSearch, run_steps, cores);
  w.option = basins && w.bytes > kAnnounceBytes ? "--ks-scale" : "--directions";
  w.reduce = "fewer scales (--ks-scale a:b:steps), fewer --directions, or --no-basin";
  return w;
}

}  // namespace

void register_region(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "region", "Attraction region versus k_s: the certified radius ((46) and W tests, with the guard (6)) and the "
                "basin found by simulation");
  auto o = std::make_shared<RegionCliOptions>();
  const RegionSweepOptions defaults;
  add_scenario_options(*cmd, o->scenario);
  cmd->add_option("--ks-scale", o->ks_scale,
                  fmt::format("Scales c of k_s = c*k_s0, log-spaced: a:b:steps (default {:g}:{:g}:{})", defaults.scale_min,
                              defaults.scale_max, defaults.scale_steps));
  cmd->add_option("--axis", o->axis, "Scale only the diagonal entry i of k_s (1-based); default: all of k_s")
      ->check(integer_in(1, 1'000'000));
  auto* directions = add_setting_option(*cmd, "--directions", "region.directions", o->directions,
                                        "Basin search directions: the +-axes, then random unit vectors");
  cmd->add_option("--beta-margin", o->beta_margin,
                  "Use beta_ii = F * beta_required (33) at the analysis point (F > 1; not the paper's beta)")
      ->check(kFinite)
      ->check(number_above(1.0, "must be above 1"));
  cmd->add_option("--deviation", o->deviation,
                  "Analysis point theta* = theta_hat*(1+d): relative deviations d1,...,dm, one per array (each > -1); "
                  "default theta_hat")
      ->delimiter(',')
      ->check(kFinite);
  add_threads_option(*cmd, o->threads);
  cmd->add_flag("--no-basin", o->no_basin, "Certificates and the reference run only (no basin simulations)")
      ->excludes(directions);
  add_output_options(*cmd, o->out, "region.json, region.csv and the SVG figures");
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the table");
  name_option_flags(*cmd, {{"deviation", "--deviation"}, {"beta_margin", "--beta-margin"}, {"axis", "--axis"}});
  cmd->callback([o] {
    check_output_target(o->out);
    const Configuration c = load_configuration(o->scenario);
    const Scenario& s = c.scenario;
    RegionSweepOptions ro = region_sweep_options(c.run);
    if (o->ks_scale) parse_ks_scale(*o->ks_scale, s.gains.k_s, ro);
    if (o->axis) {
      if (*o->axis > s.n()) throw InputError("--axis", fmt::format("{} is not a state index (1..{})", *o->axis, s.n()));
      ro.axis = *o->axis - 1;
    }
    if (o->directions) ro.settings.directions = *o->directions;
    ro.beta_margin = o->beta_margin;
    if (!o->deviation.empty())
      ro.deviation = Eigen::Map<const Eigen::VectorXd>(o->deviation.data(), static_cast<Eigen::Index>(o->deviation.size()));
    ro.threads = o->threads;
    ro.basins = o->no_basin ? RegionBasins::Skip : RegionBasins::Simulate;
    check_work("region", region_work(ro));
    Progress progress("region", progress_display(o->json));
    ro.progress = [&progress](std::int64_t done, std::int64_t total) { progress(done, total); };
    const RegionSweepResult r = sweep_region(s, ro);
    if (o->out.requested()) {
      OutputFiles files{{"region.json", json_text(region_json(s, r))}, {"region.csv", region_csv(r)}};
      for (auto& f : region_figures(s, r)) files.push_back(std::move(f));
      write_outputs(o->out, files);
    }
    if (o->json) fmt::print("{}\n", json_text(region_json(s, r)));
    else fmt::print("{}", region_text(s, r));
    if (r.status != RegionSweepStatus::Certified) throw CommandExit{kNegativeVerdict};
  });
}

}  // namespace sjacert::cli
