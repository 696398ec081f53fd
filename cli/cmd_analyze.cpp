// sjacert analyze: the certificate of one parameter point (no mathematics here).
#include <fmt/format.h>

#include "analysis/certificate/certification.hpp"
#include "analysis/certificate/parameter_point.hpp"
#include "cli/common.hpp"
#include "reports/certification_report.hpp"

namespace sjacert::cli {

namespace {
struct AnalyzeCliOptions {
  ScenarioOptions scenario;
  std::vector<double> deviation;
  std::vector<double> theta1;
  std::vector<double> theta2;
  bool json = false;
};

Eigen::VectorXd to_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}
}  // namespace

void register_analyze(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "analyze", "Certify one parameter point: S*T decomposition, Assumption 3, dominance, beta bound, k_s condition");
  auto o = std::make_shared<AnalyzeCliOptions>();
  add_scenario_options(*cmd, o->scenario);
  auto* dev = cmd->add_option("--deviation", o->deviation,
                              "Relative deviations d1,...,dm of theta* from the estimates, one per array "
                              "(theta* = theta_hat*(1+d), for theta1 and theta2; each > -1)")
                  ->delimiter(',')
                  ->check(kFinite);
  auto* t1 = cmd->add_option("--theta1", o->theta1, "theta1* per array, a1,...,am (with --theta2)")
                 ->delimiter(',')
                 ->check(kFinite);
  auto* t2 = cmd->add_option("--theta2", o->theta2, "theta2* per array, b1,...,bm (with --theta1)")
                 ->delimiter(',')
                 ->check(kFinite);
  dev->excludes(t1)->excludes(t2);
  t1->needs(t2);
  t2->needs(t1);
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the text report");
  cmd->callback([o] {
    const Configuration c = load_configuration(o->scenario);
    const Scenario& s = c.scenario;
    SjaParameters theta = nominal_point(s);
    if (!o->deviation.empty()) {
      theta = point_from_deviation(s, to_vector(o->deviation), "--deviation");
    } else if (!o->theta1.empty()) {
      theta.theta1 = to_vector(o->theta1);
      theta.theta2 = to_vector(o->theta2);
      validate_point(s, theta, "--theta1", "--theta2");
    }
    const CertificationResult r = analyze(s, theta);
    if (o->json) fmt::print("{}\n", json_text(certification_json(s, r)));
    else fmt::print("{}", certification_text(s, r));
    if (!r.certified()) throw CommandExit{kNegativeVerdict};
  });
}

}  // namespace sjacert::cli
