#include "analysis/simulation/physical_limits.hpp"

#include <algorithm>
#include <vector>

#include <fmt/format.h>

namespace sjacert {

bool within_limits(const Scenario& s, const SimulationSummary& y) {
  return !(s.u_limit.size() && y.u_limit_use > 1.0) && !(s.v_limit.size() && y.v_limit_use > 1.0);
}

LimitsCheck check_limits(const Scenario& s, std::span<const SimulationSummary> summaries,
                         std::span<const std::int64_t> indices, std::string_view what) {
  LimitsCheck c;
  c.u_set = s.u_limit.size() > 0;
  c.v_set = s.v_limit.size() > 0;
  c.runs = static_cast<std::int64_t>(summaries.size());
  for (std::size_t k = 0; k < summaries.size(); ++k) {
    const SimulationSummary& y = summaries[k];
    const std::int64_t index = indices.empty() ? static_cast<std::int64_t>(k) : indices[k];
    c.peak_u = std::max(c.peak_u, y.peak_u);
    c.peak_v = std::max(c.peak_v, y.peak_v);
    if (c.u_set && (c.u_worst < 0 || y.u_limit_use > c.u_use)) c.u_use = y.u_limit_use, c.u_worst = index;
    if (c.v_set && (c.v_worst < 0 || y.v_limit_use > c.v_use)) c.v_use = y.v_limit_use, c.v_worst = index;
    if (!within_limits(s, y)) ++c.exceeded;
  }
  const bool one_run = c.runs == 1;
  const std::string sampled = fmt::format("sampled: {} {}", c.runs, what);
  if (!c.u_set && !c.v_set) {
    c.status = LimitsStatus::NotSet;
    c.message = fmt::format("not checked: no physical limits set (sja.u_limit, sja.v_limit); peak |u| {:.4g} deg, peak v "
                            "{:.4g} V",
                            c.peak_u, c.peak_v);
    return c;
  }
  c.status = c.exceeded > 0 ? LimitsStatus::Exceeded : LimitsStatus::Within;
  // "cases" names the runs, "case" one of them.
  const std::string_view one = what.ends_with("s") ? what.substr(0, what.size() - 1) : what;
  auto part = [&](bool set, std::string_view quantity, std::string_view key, double use, std::int64_t worst) {
    if (!set) return fmt::format("{} not set", key);
    if (one_run) return fmt::format("{} up to {:.4g} % of {}", quantity, 100.0 * use, key);
    return fmt::format("{} up to {:.4g} % of {} ({} {})", quantity, 100.0 * use, key, one, worst);
  };
  const std::string head = one_run ? (c.exceeded > 0 ? std::string("EXCEEDED") : std::string("within the limits"))
                           : c.exceeded > 0 ? fmt::format("EXCEEDED in {} of {} {}", c.exceeded, c.runs, what)
                                            : fmt::format("within the limits in all {} {}", c.runs, what);
  c.message = fmt::format("{}: {}; {}{}", head, part(c.u_set, "|u|", "sja.u_limit", c.u_use, c.u_worst),
                          part(c.v_set, "v", "sja.v_limit", c.v_use, c.v_worst),
                          one_run ? std::string() : " (" + sampled + ")");
  return c;
}

LimitsCheck check_limits(const Scenario& s, const MonteCarloResult& study) {
  std::vector<SimulationSummary> summaries;
  std::vector<std::int64_t> indices;
  summaries.reserve(study.cases.size());
  indices.reserve(study.cases.size());
  for (const MonteCarloCase& c : study.cases) {
    summaries.push_back(c.simulation.summary);
    indices.push_back(c.index);
  }
  return check_limits(s, summaries, indices, "cases");
}

}  // namespace sjacert
