// Writing a configuration back to TOML (model/scenario_io.hpp).
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "model/enum_names.hpp"
#include "model/sha256.hpp"
#include "model/scenario_io.hpp"
#include "model/validation.hpp"

namespace sjacert {

namespace {

/// A TOML float literal with the shortest decimal that reads back exactly ("0.1", "20.0").
std::string number(double v) {
  std::string s = format_value(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string quoted(std::string_view s) {
  // A one-line basic string, newlines escaped: toml++ writes a string holding a newline as a
  // multi-line literal string, and a newline right after its opening delimiter is dropped when
  // read (TOML 1.0), so a leading newline did not survive the round trip.
  std::ostringstream out;
  out << toml::toml_formatter{toml::value<std::string>(std::string(s)),
                              toml::toml_formatter::default_flags & ~toml::format_flags::allow_multi_line_strings &
                                  ~toml::format_flags::allow_literal_strings};
  return out.str();
}

/// Text for a comment line: control characters (not allowed in TOML comments) become '?'.
std::string comment_text(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if ((static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7f) c = '?';
  return out;
}

std::string vector(const Eigen::VectorXd& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + number(v(i));
  return out + "]";
}

std::string matrix(const Eigen::MatrixXd& M, std::size_t indent) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    out += (i ? ",\n" + std::string(indent + 1, ' ') : "") + vector(M.row(i).transpose());
  return out + "]";
}

class Writer {
 public:
  Writer(const std::map<std::string, std::string>& comments, const std::set<std::string>& pinned, std::string model)
      : comments_(comments), pinned_(pinned), model_(std::move(model)) {}

  void table(const std::string& name) {
    table_ = name;
    out_ += fmt::format("\n{}[{}]\n", comment(fmt::format("[{}]", name)), name);
  }
  void entry(const std::string& key, const std::string& value) {
    const std::string path = table_ + "." + key;
    values_[path] = value;
    out_ += comment(path) + marker(path, value) + key + " = " + value + "\n" + comment(path + "#after");
  }
  void matrix_entry(const std::string& key, const Eigen::MatrixXd& M) {
    entry(key, matrix(M, key.size() + 3));
  }
  /// An inline table whose comment is stored under "[table.key]".
  void inline_table(const std::string& key, const std::string& body) {
    const std::string path = fmt::format("[{}.{}]", table_, key);
    values_[table_ + "." + key] = "{ " + body + " }";
    out_ += fmt::format("{}{}{} = {{ {} }}\n{}", comment(path), marker(path, "{ " + body + " }"), key, body,
                        comment(path + "#after"));
  }
  /// The fingerprint line below a pinned note: of the value, or for the description and the
  /// notes, of the model.
  std::string marker(const std::string& path, const std::string& value) const {
    if (!pinned_.count(path)) return "";
    if (path == "scenario.description" || path == "scenario.notes") return std::string(kModelMarker) + model_ + ")\n";
    if (comment(path).empty()) return "";
    return std::string(kValueMarker) + value_fingerprint(value) + ")\n";
  }
  const std::map<std::string, std::string>& values() const { return values_; }
  std::string comment(const std::string& key) const {
    const auto it = comments_.find(key);
    return it == comments_.end() ? std::string() : it->second;
  }
  std::string str() const { return out_; }
  std::string& text() { return out_; }

 private:
  const std::map<std::string, std::string>& comments_;
  const std::set<std::string>& pinned_;
  std::string model_;
  std::map<std::string, std::string> values_;
  std::string table_;
  std::string out_;
};

void write_optimize_settings(Writer& w, const OptimizeSettings& o) {
  auto bounds = [](const GainBounds& b) { return fmt::format("[{}, {}]", number(b.min), number(b.max)); };
  w.table("optimize");
  if (o.k_s) w.entry("k_s_bounds", bounds(*o.k_s));
  if (o.beta) w.entry("beta_bounds", bounds(*o.beta));
  if (o.gamma) w.entry("gamma_bounds", bounds(*o.gamma));
  w.entry("bound_factor", number(o.bound_factor));
  w.entry("scale", quoted(to_string(o.scale)));
  w.entry("vary_epsilon_sat", o.vary_epsilon_sat ? "true" : "false");
  w.entry("epsilon_sat_bounds", bounds(o.epsilon_sat));
  w.entry("vary_allocation", o.vary_allocation ? "true" : "false");
  w.entry("allocation_bound", number(o.allocation_bound));
  w.entry("quantile", number(o.quantile));
  w.entry("weight_tracking", number(o.weight_tracking));
  w.entry("weight_peak_u", number(o.weight_peak_u));
  w.entry("weight_peak_v", number(o.weight_peak_v));
  w.entry("weight_clipped", number(o.weight_clipped));
  w.entry("failure_cost", number(o.failure_cost));
  w.entry("unconverged_cost", number(o.unconverged_cost));
  w.entry("keep_certificate", o.keep_certificate ? "true" : "false");
  if (o.v_max) w.entry("v_max", number(*o.v_max));
  w.entry("require_convergence", o.require_convergence ? "true" : "false");
  w.entry("ks_condition", quoted(to_string(o.ks_condition)));
  w.entry("beta_condition", quoted(to_string(o.beta_condition)));
  w.entry("certificate_points", quoted(to_string(o.certificate_points)));
  if (o.min_p_star) w.entry("min_p_star", number(*o.min_p_star));
  w.entry("train_cases", std::to_string(o.train_cases));
  w.entry("train_seed", std::to_string(o.train_seed));
  if (o.train_deviation) w.entry("train_deviation", number(*o.train_deviation));
  w.entry("validate_cases", std::to_string(o.validate_cases));
  w.entry("validate_seed", std::to_string(o.validate_seed));
  if (o.validate_deviation) w.entry("validate_deviation", number(*o.validate_deviation));
}

/// The model's value texts in the order written: what the description and notes are about.
std::string model_text(const Scenario& s) {
  std::string t;
  for (const Eigen::MatrixXd* M : {&s.A, &s.B, &s.B_hat}) t += matrix(*M, 0) + "\n";
  for (const Eigen::VectorXd* v : {&s.theta_hat.theta1, &s.theta_hat.theta2, &s.theta_true.theta1, &s.theta_true.theta2})
    t += vector(*v) + "\n";
  return t;
}

Writer write_configuration(const Configuration& c) {
  const Scenario& s = c.scenario;
  Writer w(c.comments, c.pinned_comments, value_fingerprint(model_text(s)));
  w.text() = w.comment("") + fmt::format("{} '{}' (from {}).\n", kWriterHeader, comment_text(s.name), comment_text(s.source));

  w.table("scenario");
  w.entry("name", quoted(s.name));
  w.entry("description", quoted(s.description));
  w.entry("state_units", quoted(s.state_units));
  if (!s.notes.empty()) {
    std::string list = "[\n";
    for (const std::string& note : s.notes) list += "  " + quoted(note) + ",\n";
    w.entry("notes", list + "]");
  }

  w.table("plant");
  w.matrix_entry("A", s.A);
  w.matrix_entry("B", s.B);
  w.matrix_entry("B_hat", s.B_hat);

  w.table("sja");
  w.entry("theta1_hat", vector(s.theta_hat.theta1));
  w.entry("theta2_hat", vector(s.theta_hat.theta2));
  w.entry("theta1", vector(s.theta_true.theta1));
  w.entry("theta2", vector(s.theta_true.theta2));
  if (s.u_limit.size()) w.entry("u_limit", vector(s.u_limit));
  if (s.v_limit.size()) w.entry("v_limit", vector(s.v_limit));

  w.table("reference");
  w.matrix_entry("A_m", s.reference.A_m);
  w.entry("B_m", vector(s.reference.B_m));
  const ReferenceInput& in = s.reference.input;
  // kind = "zero" uses none of the other keys (the reader warns about them).
  if (in.kind == ReferenceInput::Kind::Zero)
    w.inline_table("input", fmt::format("kind = {}", quoted(to_string(in.kind))));
  else
    w.inline_table("input", fmt::format("kind = {}, amplitude = {}, frequency = {}, phase = {}, step_time = {}",
                                        quoted(to_string(in.kind)), number(in.amplitude), number(in.frequency),
                                        number(in.phase), number(in.step_time)));

  w.table("gust");
  w.entry("enabled", s.gust.enabled ? "true" : "false");
  if (s.gust.enabled) {
    w.entry("U_ds", number(s.gust.U_ds));
    w.entry("H", number(s.gust.H));
    w.entry("V0", number(s.gust.V0));
    w.entry("onset", number(s.gust.onset));
    w.entry("direction", vector(s.gust.direction));
  }

  w.table("gains");
  w.entry("k_s", vector(s.gains.k_s));
  w.entry("beta", vector(s.gains.beta));
  w.entry("gamma", number(s.gains.gamma));

  w.table("controller");
  w.entry("epsilon_sat", number(s.controller.epsilon_sat));
  w.entry("mu1_sign", quoted(to_string(s.controller.mu1_sign)));
  if (s.controller.allocation) w.matrix_entry("allocation", *s.controller.allocation);
  if (s.controller.state_order) w.entry("state_order", fmt::format("[{}]", fmt::join(*s.controller.state_order, ", ")));
  if (s.controller.sample_period > 0.0) w.entry("sample_period", number(s.controller.sample_period));
  if (s.controller.delay > 0.0) w.entry("delay", number(s.controller.delay));

  w.table("uncertainty");
  for (const auto& [key, b] : {std::pair{"theta1_deviation", &s.uncertainty.theta1},
                               std::pair{"theta2_deviation", &s.uncertainty.theta2}}) {
    if (b->is_symmetric()) {
      w.entry(key, vector(b->minus));
    } else {
      w.entry(std::string(key) + "_minus", vector(b->minus));
      w.entry(std::string(key) + "_plus", vector(b->plus));
    }
  }
  if (!s.uncertainty.source.empty()) w.entry("source", quoted(s.uncertainty.source));

  w.table("initial");
  w.entry("x0", vector(s.x0));
  w.entry("xm0", vector(s.xm0));

  const SimulationSettings& sim = c.run.simulation;
  w.table("simulation");
  w.entry("horizon", number(sim.horizon));
  w.entry("integrator", quoted(to_string(sim.integrator)));
  w.entry("step", number(sim.step));
  w.entry("abs_tol", number(sim.abs_tol));
  w.entry("rel_tol", number(sim.rel_tol));
  w.entry("min_step", number(sim.min_step));
  w.entry("record_interval", number(sim.record_interval));
  w.entry("divergence_bound", number(sim.divergence_bound));
  w.entry("max_steps", std::to_string(sim.max_steps));

  const MonteCarloSettings& mc = c.run.montecarlo;
  w.table("montecarlo");
  w.entry("cases", std::to_string(mc.cases));
  w.entry("seed", std::to_string(mc.seed));
  w.entry("tail_fraction", number(mc.criterion.tail_fraction));
  w.entry("converged_tolerance", number(mc.criterion.tolerance));

  const RegionSettings& rg = c.run.region;
  w.table("region");
  w.entry("rho_f", vector(Eigen::Map<const Eigen::VectorXd>(rg.rho_f.data(), static_cast<Eigen::Index>(rg.rho_f.size()))));
  w.entry("directions", std::to_string(rg.directions));
  w.entry("seed", std::to_string(rg.seed));
  w.entry("relative_tolerance", number(rg.relative_tolerance));
  w.entry("initial_radius", number(rg.initial_radius));
  w.entry("max_radius", number(rg.max_radius));
  w.entry("box_samples", std::to_string(rg.box_samples));
  w.entry("max_run_steps", std::to_string(rg.max_run_steps));
  write_optimize_settings(w, c.run.optimize);
  return w;
}

}  // namespace

std::string configuration_to_toml(const Configuration& c) { return write_configuration(c).str(); }

std::map<std::string, std::string> written_values(const Configuration& c) {
  Configuration bare;
  bare.scenario = c.scenario;
  bare.run = c.run;
  return write_configuration(bare).values();
}

std::string value_fingerprint(std::string_view text) { return sha256_hex(text).substr(0, 12); }

std::string model_fingerprint(const Configuration& c) { return value_fingerprint(model_text(c.scenario)); }

std::string scenario_to_toml(const Scenario& scenario) {
  Configuration c;
  c.scenario = scenario;
  return configuration_to_toml(c);
}

}  // namespace sjacert
