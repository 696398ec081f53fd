#include "reports/robustness_report.hpp"

#include <cmath>

#include <fmt/format.h>

#include "reports/json_util.hpp"
#include "reports/number_format.hpp"

namespace sjacert {

namespace {

nlohmann::json search_json(const RobustnessSearch& s) {
  return {{"largest_passing", number_or_null(s.largest_passing)},
          {"smallest_failing", number_or_null(s.smallest_failing)},
          {"limit", s.limit},
          {"spectral_radius", number_or_null(s.spectral_radius)},
          {"bracketed", s.bracketed()}};
}

/// "0.0123 s (fails at 0.0125 s)", "at least 1 s (the search limit)", "none (fails at 0)".
std::string search_text(const RobustnessSearch& s) {
  if (std::isnan(s.largest_passing)) return "none: some case fails even at 0";
  std::string linear;
  if (!std::isnan(s.spectral_radius))
    linear = s.spectral_radius < 1.0
                 ? fmt::format("; linear part at theta_hat stable there, spectral radius {} per sample",
                               format_number(s.spectral_radius, 6))
                 : fmt::format("; linear part at theta_hat UNSTABLE there (spectral radius {} per sample): the cases "
                               "converged over the horizon only",
                               format_number(s.spectral_radius, 6));
  if (std::isnan(s.smallest_failing))
    return fmt::format("at least {} s (every case converges up to the search limit){}", format_number(s.largest_passing, 4),
                       linear);
  return fmt::format("{} s (some case fails at {} s){}", format_number(s.largest_passing, 4),
                     format_number(s.smallest_failing, 4), linear);
}

}  // namespace

nlohmann::json robustness_json(const Scenario& sc, const SampledRobustnessResult& r) {
  nlohmann::json probes = nlohmann::json::array();
  for (const RobustnessProbe& p : r.probes)
    probes.push_back({{"parameter", p.parameter}, {"value", p.value}, {"converged", p.converged}, {"cases", p.cases}});
  return {{"scenario", sc.name},
          {"max_sample_period", number_or_null(r.period.largest_passing)},
          {"max_delay", number_or_null(r.delay.largest_passing)},
          {"sample_period", search_json(r.period)},
          {"delay", search_json(r.delay)},
          {"configured", {{"sample_period", r.configured_sample_period},
                          {"delay", r.configured_delay},
                          {"converged", r.configured_converged},
                          {"cases", r.cases}}},
          {"cases", r.cases},
          {"seed", r.seed},
          {"probes", probes},
          {"guarantee", r.guarantee}};
}

std::string robustness_text(const Scenario& sc, const SampledRobustnessResult& r) {
  std::string out = fmt::format(
      "Sampled-data robustness of '{}': the controller sampled with a zero-order hold and a transport delay\n", sc.name);
  out += fmt::format("  configured: sample period {} s, delay {} s: {} of {} cases converge\n",
                     format_number(r.configured_sample_period, 4), format_number(r.configured_delay, 4),
                     r.configured_converged, r.cases);
  out += fmt::format("  largest sample period (delay as configured): {}\n", search_text(r.period));
  out += fmt::format("  largest delay (sample period as configured{}): {}\n",
                     r.configured_sample_period > 0.0 ? "" : ", 0: the computer at every RK4 step",
                     search_text(r.delay));
  out += "  " + r.guarantee + "\n";
  return out;
}

SampledFields robustness_sampled_fields() { return {true, {}, {}}; }

}  // namespace sjacert
