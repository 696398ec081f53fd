#include "reports/margins_report.hpp"

#include <cmath>

#include <fmt/format.h>

#include "reports/json_util.hpp"
#include "reports/number_format.hpp"

namespace sjacert {

namespace {

/// +∞ and 0 of a margin that has no crossing are written as null in JSON ("none").
nlohmann::json margin_json(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string margin_text(double v, int digits = 4) { return std::isinf(v) ? "none" : format_number(v, digits); }

}  // namespace

nlohmann::json margins_json(const Scenario& s, const LoopMarginsResult& r) {
  nlohmann::json points = nlohmann::json::array();
  for (const MarginPoint& p : r.points) {
    nlohmann::json channels = nlohmann::json::array();
    for (const ChannelMargins& c : p.channels)
      channels.push_back({{"gain_margin_upper", margin_json(c.gain_margin_upper)},
                          {"gain_margin_lower", c.gain_margin_lower > 0.0 ? nlohmann::json(c.gain_margin_lower) : nlohmann::json(nullptr)},
                          {"phase_margin_deg", margin_json(c.phase_margin)},
                          {"phase_crossover", number_or_null(c.phase_crossover)},
                          {"delay_margin", margin_json(c.delay_margin)},
                          {"disk_margin", margin_json(c.disk_margin)}});
    points.push_back({{"name", p.name},
                      {"lambda", to_json(p.lambda)},
                      {"stable", p.stable},
                      {"spectral_abscissa", p.spectral_abscissa},
                      {"channels", channels},
                      {"disk_margin", margin_json(p.disk_margin)}});
  }
  return {{"scenario", s.name},
          {"points", points},
          {"corners", r.corners_all ? "all" : "uniform"},
          {"worst",
           {{"gain_margin_upper", margin_json(r.gain_margin_upper)},
            {"gain_margin_lower", r.gain_margin_lower > 0.0 ? nlohmann::json(r.gain_margin_lower) : nlohmann::json(nullptr)},
            {"phase_margin_deg", margin_json(r.phase_margin)},
            {"delay_margin", margin_json(r.delay_margin)},
            {"disk_margin", margin_json(r.disk_margin)}}},
          {"unstable_points", r.unstable_points},
          {"guarantee", r.guarantee},
          {"message", r.message}};
}

std::string margins_text(const Scenario& s, const LoopMarginsResult& r) {
  std::string out = fmt::format("Classical margins of '{}': the linear part of the loop broken at the plant input "
                                "(sign term of mu1 removed, guard inactive)\n",
                                s.name);
  out += fmt::format("{:<16} {:>7} {:>10} {:>10} {:>10} {:>10} {:>11} {:>9}\n", "point", "channel", "GM low", "GM up",
                     "PM [deg]", "at [rad/s]", "delay [s]", "disk");
  for (const MarginPoint& p : r.points) {
    if (!p.stable) {
      out += fmt::format("{:<16} UNSTABLE (spectral abscissa {:.4g}): no margin\n", p.name, p.spectral_abscissa);
      continue;
    }
    // θ̂ in full; a corner by its worst channel (the table stays short for 2^m corners).
    const bool nominal = &p == &r.points.front();
    for (std::size_t j = 0; j < p.channels.size(); ++j) {
      const ChannelMargins& c = p.channels[j];
      if (!nominal) {
        bool worst = true;
        for (const ChannelMargins& d : p.channels) worst = worst && c.phase_margin <= d.phase_margin;
        if (!worst) continue;
      }
      out += fmt::format("{:<16} {:>7} {:>10} {:>10} {:>10} {:>10} {:>11} {:>9}\n", p.name, j + 1,
                         c.gain_margin_lower > 0.0 ? format_number(c.gain_margin_lower, 4) : "none",
                         margin_text(c.gain_margin_upper), margin_text(c.phase_margin), format_number(c.phase_crossover, 4),
                         margin_text(c.delay_margin), margin_text(c.disk_margin, 3));
    }
  }
  out += fmt::format("multivariable disk margin (all channels at once), worst: {}\n", margin_text(r.disk_margin, 4));
  out += r.message + "\n";
  out += r.guarantee + "\n";
  return out;
}

SampledFields margins_sampled_fields() { return {false, {"channels", "worst", "disk_margin"}, {}}; }

}  // namespace sjacert
