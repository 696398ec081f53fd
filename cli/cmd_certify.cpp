// sjacert certify: the box verdict (three methods) and p*.
#include <fmt/format.h>

#include "analysis/envelope.hpp"
#include "cli/common.hpp"
#include "model/input_error.hpp"
#include "reports/envelope_report.hpp"

namespace sjacert::cli {

namespace {
struct CertifyOptions {
  ScenarioOptions scenario;
  double deviation = -1.0;
  double tolerance = 1e-4;
  long max_boxes = 400'000;
  bool json = false;
};
}  // namespace

void register_certify(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "certify", "Verify the conditions over the whole parameter box (corners, optimized, verified) and compute p*");
  auto o = std::make_shared<CertifyOptions>();
  add_scenario_options(*cmd, o->scenario);
  cmd->add_option("--deviation", o->deviation,
                  "Relative deviation p of theta1 (box [1-p, 1+p] per array), e.g. 0.357 (default: the scenario's box)");
  cmd->add_option("--tolerance", o->tolerance, "Bisection tolerance of p* (absolute in p)")->capture_default_str();
  cmd->add_option("--max-boxes", o->max_boxes, "Box budget of one rigorous branch and bound")->capture_default_str();
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the table");
  cmd->callback([o] {
    const Scenario s = load_scenario(o->scenario);
    if (o->deviation != -1.0 && !(o->deviation >= 0.0 && o->deviation < 1.0))
      throw InputError("--deviation", fmt::format("{} must lie in [0, 1) (a fraction, 0.357 = 35.7 %)", o->deviation));
    if (!(o->tolerance > 0.0 && o->tolerance < 1.0)) throw InputError("--tolerance", "must lie in (0, 1)");
    if (o->max_boxes < 1) throw InputError("--max-boxes", "must be at least 1");
    const EnvelopeAnalyzer analyzer(s);
    const ParameterBox box = o->deviation == -1.0 ? scenario_box(s) : deviation_box(s, o->deviation);
    BoxAnalysisOptions bo;
    bo.max_boxes = o->max_boxes;
    CertifyReport report;
    report.box = analyzer.analyze(box, bo);
    report.disturbance_samples = analyzer.samples().samples();
    PStarOptions po;
    po.tolerance = o->tolerance;
    po.max_boxes = o->max_boxes;
    Progress progress("certify p*", !o->json);
    po.progress = [&progress](int done, int total) { progress(done, 2 * total); };
    report.p_star = analyzer.p_star(BoxCondition::Dominance, po);
    po.progress = [&progress](int done, int total) { progress(total + done, 2 * total); };
    report.p_star_beta = analyzer.p_star(BoxCondition::Beta, po);
    if (o->json) fmt::print("{}\n", certify_json(s, report).dump(2));
    else fmt::print("{}", certify_text(s, report));
    if (!report.box.certified) throw CommandExit{1};
  });
}

}  // namespace sjacert::cli
