// sjacert certify: the box verdict (three methods) and p*.
#include <fmt/format.h>

#include "analysis/box/envelope.hpp"
#include "cli/common.hpp"
#include "reports/envelope_report.hpp"

namespace sjacert::cli {

namespace {
struct CertifyCliOptions {
  ScenarioOptions scenario;
  std::optional<double> deviation;
  PStarOptions p_star;  ///< --tolerance and --max-boxes bind here
  bool json = false;
};
}  // namespace

void register_certify(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "certify", "Verify the conditions over the whole parameter box (corners, optimized, verified) and compute p*");
  auto o = std::make_shared<CertifyCliOptions>();
  add_scenario_options(*cmd, o->scenario);
  cmd->add_option("--deviation", o->deviation,
                  "Relative deviation p of theta1 (box [1-p, 1+p] per array), e.g. 0.357 (default: the scenario's box)")
      ->check(kFinite)
      ->check(CLI::Range(0.0, 0.999999));
  cmd->add_option("--tolerance", o->p_star.tolerance, "Bisection tolerance of p* (absolute in p)")
      ->check(kFinite)
      ->check(CLI::Range(1e-12, 0.5))
      ->capture_default_str();
  cmd->add_option("--max-boxes", o->p_star.max_boxes, "Box budget of one rigorous branch and bound")
      ->check(integer_in(1, 1'000'000'000))
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the table");
  cmd->callback([o] {
    const Configuration c = load_configuration(o->scenario);
    const Scenario& s = c.scenario;
    Progress progress("certify p*", progress_display(o->json));
    BoxCertificationOptions bo;
    bo.deviation = o->deviation;
    bo.p_star = o->p_star;
    bo.progress = [&progress](int done, int total) { progress(done, total); };
    const BoxCertification report = certify(EnvelopeAnalyzer(s), bo);
    if (o->json) fmt::print("{}\n", json_text(certify_json(s, report)));
    else fmt::print("{}", certify_text(s, report));
    if (!report.analysis.certified) throw CommandExit{kNegativeVerdict};
  });
}

}  // namespace sjacert::cli
