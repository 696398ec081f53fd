#include "analysis/box/certify_box.hpp"

#include <fmt/format.h>

#include "model/input_error.hpp"
#include "model/validation.hpp"

namespace sjacert {

void BoxCertificationOptions::validate() const {
  if (deviation && !(*deviation >= 0.0 && *deviation < 1.0))
    fail_constraint("", "deviation", *deviation, "must lie in [0, 1)");
  if (!(p_star.tolerance >= 1e-12 && p_star.tolerance <= 0.5))
    fail_constraint("", "p_star.tolerance", p_star.tolerance, "must lie in [1e-12, 0.5]");
  if (p_star.max_boxes < 1) fail_constraint("", "p_star.max_boxes", static_cast<double>(p_star.max_boxes), "must be >= 1");
}

BoxCertification certify(const EnvelopeAnalyzer& analyzer, const BoxCertificationOptions& options) {
  options.validate();
  const Scenario& s = analyzer.scenario();
  BoxCertification r;
  const ParameterBox box = options.deviation ? deviation_box(s, *options.deviation) : scenario_box(s);
  r.box_source = options.deviation ? fmt::format("--deviation {}", *options.deviation)
                 : !s.uncertainty.source.empty()
                     ? s.uncertainty.source
                     : fmt::format("the [uncertainty] section of {}", s.source);
  BoxAnalysisOptions bo = options.analysis;
  bo.max_boxes = options.p_star.max_boxes;
  r.analysis = analyzer.analyze(box, bo);
  r.disturbance_samples = analyzer.samples().samples();
  PStarOptions po = options.p_star;
  const BoxCondition conditions[] = {BoxCondition::Dominance, BoxCondition::Beta, BoxCondition::Certificate};
  PStarResult* out[] = {&r.p_star, &r.p_star_beta, &r.p_star_certificate};
  for (int k = 0; k < 3; ++k) {
    if (options.progress) po.progress = [&, k](int done, int total) { options.progress(k * total + done, 3 * total); };
    *out[k] = analyzer.p_star(conditions[k], po);
  }
  return r;
}

}  // namespace sjacert
