#include "analysis/identification/identified_box.hpp"

#include <fmt/format.h>

#include "model/enum_names.hpp"

namespace sjacert {

IdentifiedBox identified_box(const IdentificationResult& r, const Scenario& sc, const std::string& command) {
  IdentifiedBox box;
  const int m = static_cast<int>(r.arrays.size());
  box.theta_hat.theta1.resize(m);
  box.theta_hat.theta2.resize(m);
  RelativeBounds& b1 = box.uncertainty.theta1;
  RelativeBounds& b2 = box.uncertainty.theta2;
  for (RelativeBounds* b : {&b1, &b2}) {
    b->minus.resize(m);
    b->plus.resize(m);
  }
  std::string held;
  std::vector<std::string> missing, not_positive;
  for (int j = 0; j < m; ++j) {
    const ArrayEstimate& a = r.arrays[static_cast<std::size_t>(j)];
    const struct {
      const ParameterEstimate& p;
      double scenario_hat, scenario_minus, scenario_plus;
      double &hat, &minus, &plus;
      const char* name;
    } items[2] = {{a.theta1, sc.theta_hat.theta1(j), sc.uncertainty.theta1.minus(j), sc.uncertainty.theta1.plus(j),
                   box.theta_hat.theta1(j), b1.minus(j), b1.plus(j), "theta1"},
                  {a.theta2, sc.theta_hat.theta2(j), sc.uncertainty.theta2.minus(j), sc.uncertainty.theta2.plus(j),
                   box.theta_hat.theta2(j), b2.minus(j), b2.plus(j), "theta2"}};
    for (const auto& it : items) {
      switch (it.p.status) {
        case ParameterStatus::Held:
          it.hat = it.scenario_hat;
          it.minus = it.scenario_minus;
          it.plus = it.scenario_plus;
          if (held.find(it.name) == std::string::npos) held += std::string(held.empty() ? "" : ", ") + it.name;
          break;
        case ParameterStatus::Estimated:
          it.hat = it.p.value;
          it.minus = 1.0 - it.p.interval.lower / it.p.value;
          it.plus = it.p.interval.upper / it.p.value - 1.0;
          if (!(it.minus < 1.0)) not_positive.push_back(fmt::format("{}[{}]", it.name, j + 1));
          break;
        case ParameterStatus::NotIdentifiable:
        case ParameterStatus::AtBound:
          it.hat = it.p.value;
          it.minus = it.plus = std::numeric_limits<double>::quiet_NaN();
          missing.push_back(fmt::format("{}[{}] ({})", it.name, j + 1, to_string(it.p.status)));
          break;
      }
    }
  }
  auto join = [](const std::vector<std::string>& v) {
    std::string out;
    for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + v[i];
    return out;
  };
  const double level_percent = 100.0 * r.level;
  std::string& source = box.uncertainty.source;
  const bool flight = r.method == IdentificationMethod::FlightPredictionError;
  source = flight ? fmt::format("{}: intervals bounding the model error of the log, none narrower than the {:g} % confidence interval ({})",
                                command, level_percent, to_string(r.method))
                  : fmt::format("{}: {:g} % confidence intervals ({}, loss {})", command, level_percent,
                                to_string(r.method), to_string(r.loss));
  if (!held.empty()) source += fmt::format("; {} held from {}", held, sc.source);
  if (r.status != IdentificationStatus::Identified && r.status != IdentificationStatus::NotIdentifiable) {
    box.status = BoxStatus::Rejected;
    box.message = fmt::format("no box: the identification from {} is {}, its intervals are not valid", r.source,
                              to_string(r.status));
  } else if (r.status == IdentificationStatus::NotIdentifiable && missing.empty()) {
    box.status = BoxStatus::NotIdentifiable;
    box.message = "no box: " + r.message;
  } else if (!missing.empty()) {
    box.status = BoxStatus::NotIdentifiable;
    box.message = "no box: " + join(missing) + " not estimated from " + r.source;
  } else if (!not_positive.empty()) {
    box.status = BoxStatus::NotPositive;
    box.message = fmt::format("no box: the {:g} % interval of {} reaches zero (the data do not bound it away from 0)",
                              level_percent, join(not_positive));
  } else {
    box.status = BoxStatus::Formed;
    box.message =
        flight ? fmt::format("box of {} arrays whose intervals bound the estimate's error for any model error of "
                             "the log that the fit absorbs no more than it leaves (analysis/identification/flight_identification.hpp)",
                             m)
               : fmt::format("box of {} arrays at {:g} % per parameter (joint level at least {:g} % by Bonferroni)", m,
                             level_percent, std::max(0.0, 100.0 * (1.0 - 2.0 * m * (1.0 - r.level))));
  }
  return box;
}

}  // namespace sjacert
