#include "reports/falsification_report.hpp"

#include <fmt/format.h>

#include "model/enum_names.hpp"
#include "reports/json_util.hpp"
#include "reports/number_format.hpp"
#include "reports/simulation_report.hpp"

namespace sjacert {

namespace {

std::string quoted(const std::string& s) { return nlohmann::json(s).dump(); }

}  // namespace

std::string falsify_worst_layer(const Scenario& searched, const FalsifyResult& r) {
  const Scenario& w = r.worst;
  std::string t = fmt::format(
      "# The worst case of `sjacert falsify --measure {}` on '{}': {} = {}.\n"
      "# Layer it on the configuration that was searched: sjacert simulate ... --config THIS_FILE\n",
      to_string(r.measure), searched.name, to_string(r.measure), format_shortest(r.value));
  t += "\n[sja]\n";
  t += "theta1 = " + toml_vector(w.theta_true.theta1) + "\n";
  t += "theta2 = " + toml_vector(w.theta_true.theta2) + "\n";
  if (r.gust_searched) {
    t += "\n[gust]\n";
    t += "onset = " + toml_number(w.gust.onset) + "\n";
    t += "U_ds = " + toml_number(w.gust.U_ds) + "\n";
    t += "H = " + toml_number(w.gust.H) + "\n";
  }
  if (r.initial_searched) t += "\n[initial]\nx0 = " + toml_vector(w.x0) + "\n";
  if (r.reference_searched) {
    const ReferenceInput& in = w.reference.input;
    t += fmt::format("\n[reference]\ninput = {{ kind = {}, amplitude = {}, frequency = {}, phase = {}, step_time = {} }}\n",
                     quoted(std::string(to_string(in.kind))), toml_number(in.amplitude), toml_number(in.frequency),
                     toml_number(in.phase), toml_number(in.step_time));
  }
  return t;
}

nlohmann::json falsify_json(const Scenario& searched, const FalsifyOptions& o, const FalsifyResult& r,
                            std::string_view replay) {
  nlohmann::json parameters = nlohmann::json::array();
  for (const FalsifyVariable& v : r.variables)
    parameters.push_back({{"name", v.name}, {"lower", v.lower}, {"upper", v.upper}, {"value", v.value}});
  const nlohmann::json run = simulation_json(r.worst, r.worst_run);
  return {{"scenario", searched.name},
          {"measure", r.measure},
          {"budget", o.budget},
          {"simulations", r.simulations},
          {"seed", o.seed},
          {"searched",
           {{"parameters", parameters},
            {"gust_factor", r.gust_searched ? nlohmann::json(o.gust_factor) : nlohmann::json(nullptr)},
            {"initial_error", r.initial_searched ? nlohmann::json(o.initial_error) : nlohmann::json(nullptr)},
            {"reference_factor", r.reference_searched ? nlohmann::json(o.reference_factor) : nlohmann::json(nullptr)}}},
          {"worst",
           {{"value", number_or_null(r.value)},
            {"status", r.worst_run.status},
            {"step_stability", r.worst_run.step_stability},
            {"converged", r.worst_converged},
            {"theta1", to_json(r.worst.theta_true.theta1)},
            {"theta2", to_json(r.worst.theta_true.theta2)},
            {"summary", run["summary"]},
            {"replay", std::string(replay)},
            {"toml", falsify_worst_layer(searched, r)}}},
          {"nominal_value", number_or_null(r.nominal_value)},
          {"history", r.history},
          {"unstable_runs", r.unstable_runs},
          {"search_status", r.search_status},
          {"guarantee", r.guarantee},
          {"message", r.message}};
}

std::string falsify_text(const Scenario& searched, const FalsifyOptions& o, const FalsifyResult& r,
                         std::string_view replay) {
  std::string out = fmt::format("Falsification of '{}': the largest {} found in {} simulations (budget {}, seed {})\n",
                                searched.name, to_string(r.measure), r.simulations, o.budget, o.seed);
  out += fmt::format("  worst {:<18} {}\n", to_string(r.measure), format_number(r.value, 6));
  out += fmt::format("  configured scenario      {}\n", format_number(r.nominal_value, 6));
  out += fmt::format("  worst case               {}\n",
                     r.worst_run.status != SimulationStatus::Completed ? "DIVERGES"
                     : r.worst_converged                              ? "converges"
                                                                      : "DOES NOT CONVERGE");
  out += "  searched (lower .. upper: worst)\n";
  for (const FalsifyVariable& v : r.variables)
    out += fmt::format("    {:<26} {} .. {}: {}\n", v.name, format_number(v.lower, 6), format_number(v.upper, 6),
                       format_number(v.value, 8));
  out += fmt::format("  replay: {}\n", replay);
  out += fmt::format("  search: {}\n", r.search_status);
  if (r.unstable_runs > 0)
    out += fmt::format("  {} runs at an unstable RK4 step earned no credit (numerical artefacts)\n", r.unstable_runs);
  out += r.guarantee + "\n";
  return out;
}

SampledFields falsify_sampled_fields() { return {true, {}, {}}; }

}  // namespace sjacert
