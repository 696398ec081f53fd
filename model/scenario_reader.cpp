// Reading a configuration from layered TOML documents (model/scenario_io.hpp).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "model/input_error.hpp"
#include "model/scenario_io.hpp"
#include "model/settings.hpp"
#include "model/scenario_validation.hpp"
#include "model/toml_reader.hpp"
#include "model/validation.hpp"

namespace sjacert {

namespace {

/// The relative bounds of one parameter: `<key>` (symmetric, one number or one per array) or
/// `<key>_minus` and `<key>_plus` (asymmetric); zero when absent.
/// 1 + the index of the last layer that sets `key`; 0 when none does.
std::size_t last_layer_with(const TomlReader& r, const std::string& key) {
  const auto& layers = r.layers();
  for (std::size_t i = layers.size(); i-- > 0;)
    if (layers[i].root.at_path(key).node()) return i + 1;
  return 0;
}

RelativeBounds read_bounds(const TomlReader& r, const std::string& key, Eigen::Index m) {
  const std::string minus = key + "_minus", plus = key + "_plus";
  // The symmetric key and the pair are one setting: the layer that sets it last decides its
  // form, so that an identified box (the pair) layered over a preset (the symmetric key)
  // replaces the preset's bounds.  Within one layer both forms are an error.
  const std::size_t symmetric_layer = last_layer_with(r, key);
  const std::size_t pair_layer = std::max(last_layer_with(r, minus), last_layer_with(r, plus));
  r.declare({key, minus, plus});
  if (symmetric_layer > 0 && symmetric_layer == pair_layer)
    r.fail(r.has(minus) ? minus : plus, "give either " + key + " or " + minus + " and " + plus + ", not both");
  if (pair_layer > symmetric_layer) {
    if (r.has(minus) != r.has(plus))
      r.fail(r.has(minus) ? plus : minus, "missing key (" + minus + " and " + plus + " go together)");
    return {r.vector_or_scalar(minus, m), r.vector_or_scalar(plus, m)};
  }
  if (symmetric_layer > 0) return RelativeBounds::symmetric(r.vector_or_scalar(key, m));
  return RelativeBounds::symmetric(Eigen::VectorXd::Zero(m));
}

Scenario read_scenario(const TomlReader& r) {
  Scenario s;
  s.source = r.sources();
  s.name = r.string("scenario.name", "unnamed");
  s.description = r.string("scenario.description", "");
  s.state_units = r.string("scenario.state_units", s.state_units);
  s.notes = r.strings("scenario.notes");

  s.A = r.matrix("plant.A", -1, -1);
  const Eigen::Index n = s.A.rows();
  if (s.A.cols() != n) r.fail("plant.A", fmt::format("must be square, got {}×{}", n, s.A.cols()));
  s.B = r.matrix("plant.B", n, -1);
  const Eigen::Index m = s.B.cols();
  s.B_hat = r.has("plant.B_hat") ? r.matrix("plant.B_hat", n, m) : s.B;

  s.theta_hat.theta1 = r.vector("sja.theta1_hat", m);
  s.theta_hat.theta2 = r.vector("sja.theta2_hat", m);
  s.theta_true.theta1 = r.has("sja.theta1") ? r.vector("sja.theta1", m) : s.theta_hat.theta1;
  s.theta_true.theta2 = r.has("sja.theta2") ? r.vector("sja.theta2", m) : s.theta_hat.theta2;
  if (r.has("sja.u_limit")) s.u_limit = r.vector_or_scalar("sja.u_limit", m);
  if (r.has("sja.v_limit")) s.v_limit = r.vector_or_scalar("sja.v_limit", m);

  s.reference.A_m = r.matrix("reference.A_m", n, n);
  s.reference.B_m = r.vector("reference.B_m", n);
  ReferenceInput& in = s.reference.input;
  const ReferenceInput defaults;
  in.kind = r.enumeration("reference.input.kind", defaults.kind);
  in.amplitude = r.number("reference.input.amplitude", defaults.amplitude);
  in.frequency = r.number("reference.input.frequency", defaults.frequency);
  in.phase = r.number("reference.input.phase", defaults.phase);
  in.step_time = r.number("reference.input.step_time", defaults.step_time);

  r.declare({"gust.U_ds", "gust.H", "gust.V0", "gust.onset", "gust.direction"});
  s.gust.enabled = r.has("gust") && r.boolean("gust.enabled", true);
  if (s.gust.enabled) {
    s.gust.U_ds = r.number("gust.U_ds");
    s.gust.H = r.positive("gust.H");
    s.gust.V0 = r.positive("gust.V0");
    s.gust.onset = r.number("gust.onset", 0.0);
    s.gust.direction = r.vector("gust.direction", n);
  }

  s.gains.k_s = r.vector_or_scalar("gains.k_s", n);
  s.gains.beta = r.vector_or_scalar("gains.beta", n);
  s.gains.gamma = r.positive("gains.gamma");

  const ControllerSettings controller;
  s.controller.epsilon_sat = r.positive("controller.epsilon_sat", controller.epsilon_sat);
  s.controller.mu1_sign = r.enumeration("controller.mu1_sign", controller.mu1_sign);
  if (r.has("controller.allocation")) s.controller.allocation = r.matrix("controller.allocation", m, n);
  if (r.has("controller.state_order")) {
    const std::vector<std::int64_t> order = r.integers("controller.state_order", n, 0, n - 1);
    s.controller.state_order = std::vector<int>(order.begin(), order.end());
  }
  s.controller.sample_period = r.number("controller.sample_period", controller.sample_period);
  s.controller.delay = r.number("controller.delay", controller.delay);

  s.uncertainty.theta1 = read_bounds(r, "uncertainty.theta1_deviation", m);
  s.uncertainty.theta2 = read_bounds(r, "uncertainty.theta2_deviation", m);
  s.uncertainty.source = r.string("uncertainty.source", "");

  s.x0 = r.has("initial.x0") ? r.vector("initial.x0", n) : Eigen::VectorXd::Zero(n);
  s.xm0 = r.has("initial.xm0") ? r.vector("initial.xm0", n) : Eigen::VectorXd::Zero(n);
  return s;
}

/// [optimize] (issue 9): every key optional, the defaults those of OptimizeSettings.
/// An integer key read within the range of its description (model/settings.cpp), the one place
/// that states it.
std::int64_t described_integer(const TomlReader& r, const std::string& key, std::int64_t fallback) {
  const auto [lo, hi] = integer_setting_bounds(key);
  return r.integer(key, fallback, lo, hi);
}

OptimizeSettings read_optimize_settings(const TomlReader& r) {
  OptimizeSettings o;
  auto bounds = [&](const std::string& key, GainBounds b) {
    if (!r.has(key)) {
      r.declare({key});
      return b;
    }
    const Eigen::VectorXd v = r.vector(key, 2);
    return GainBounds{v(0), v(1)};
  };
  auto optional_bounds = [&](const std::string& key) -> std::optional<GainBounds> {
    if (!r.has(key)) {
      r.declare({key});
      return std::nullopt;
    }
    return bounds(key, {});
  };
  auto optional_number = [&](const std::string& key) -> std::optional<double> {
    if (!r.has(key)) {
      r.declare({key});
      return std::nullopt;
    }
    return r.number(key);
  };
  auto seed = [&](const std::string& key, std::uint64_t fallback) {
    return static_cast<std::uint64_t>(described_integer(r, key, static_cast<std::int64_t>(fallback)));
  };
  o.k_s = optional_bounds("optimize.k_s_bounds");
  o.beta = optional_bounds("optimize.beta_bounds");
  o.gamma = optional_bounds("optimize.gamma_bounds");
  o.bound_factor = r.number("optimize.bound_factor", o.bound_factor);
  o.scale = r.enumeration("optimize.scale", o.scale);
  o.vary_epsilon_sat = r.boolean("optimize.vary_epsilon_sat", o.vary_epsilon_sat);
  o.epsilon_sat = bounds("optimize.epsilon_sat_bounds", o.epsilon_sat);
  o.vary_allocation = r.boolean("optimize.vary_allocation", o.vary_allocation);
  o.allocation_bound = r.number("optimize.allocation_bound", o.allocation_bound);
  o.quantile = r.number("optimize.quantile", o.quantile);
  o.weight_tracking = r.number("optimize.weight_tracking", o.weight_tracking);
  o.weight_peak_u = r.number("optimize.weight_peak_u", o.weight_peak_u);
  o.weight_peak_v = r.number("optimize.weight_peak_v", o.weight_peak_v);
  o.weight_clipped = r.number("optimize.weight_clipped", o.weight_clipped);
  o.failure_cost = r.number("optimize.failure_cost", o.failure_cost);
  o.unconverged_cost = r.number("optimize.unconverged_cost", o.unconverged_cost);
  o.keep_certificate = r.boolean("optimize.keep_certificate", o.keep_certificate);
  o.v_max = optional_number("optimize.v_max");
  o.require_convergence = r.boolean("optimize.require_convergence", o.require_convergence);
  o.ks_condition = r.enumeration("optimize.ks_condition", o.ks_condition);
  o.beta_condition = r.enumeration("optimize.beta_condition", o.beta_condition);
  o.certificate_points = r.enumeration("optimize.certificate_points", o.certificate_points);
  o.min_p_star = optional_number("optimize.min_p_star");
  o.train_cases = described_integer(r, "optimize.train_cases", o.train_cases);
  o.train_seed = seed("optimize.train_seed", o.train_seed);
  o.train_deviation = optional_number("optimize.train_deviation");
  o.validate_cases = described_integer(r, "optimize.validate_cases", o.validate_cases);
  o.validate_seed = seed("optimize.validate_seed", o.validate_seed);
  o.validate_deviation = optional_number("optimize.validate_deviation");
  return o;
}

RunSettings read_run_settings(const TomlReader& r) {
  RunSettings run;
  SimulationSettings& sim = run.simulation;
  sim.horizon = r.number("simulation.horizon", sim.horizon);
  sim.integrator = r.enumeration("simulation.integrator", sim.integrator);
  sim.step = r.number("simulation.step", sim.step);
  sim.abs_tol = r.number("simulation.abs_tol", sim.abs_tol);
  sim.rel_tol = r.number("simulation.rel_tol", sim.rel_tol);
  sim.min_step = r.number("simulation.min_step", sim.min_step);
  sim.record_interval = r.number("simulation.record_interval", sim.record_interval);
  sim.divergence_bound = r.number("simulation.divergence_bound", sim.divergence_bound);
  sim.max_steps = described_integer(r, "simulation.max_steps", sim.max_steps);

  MonteCarloSettings& mc = run.montecarlo;
  mc.cases = described_integer(r, "montecarlo.cases", mc.cases);
  mc.seed = static_cast<std::uint64_t>(
      described_integer(r, "montecarlo.seed", static_cast<std::int64_t>(mc.seed)));
  mc.criterion.tail_fraction = r.number("montecarlo.tail_fraction", mc.criterion.tail_fraction);
  mc.criterion.tolerance = r.number("montecarlo.converged_tolerance", mc.criterion.tolerance);

  RegionSettings& rg = run.region;
  if (r.has("region.rho_f")) {
    const Eigen::VectorXd c = r.vector("region.rho_f", -1);
    rg.rho_f.assign(c.data(), c.data() + c.size());
  } else {
    r.declare({"region.rho_f"});
  }
  rg.directions = static_cast<int>(described_integer(r, "region.directions", rg.directions));
  rg.seed = static_cast<std::uint64_t>(
      described_integer(r, "region.seed", static_cast<std::int64_t>(rg.seed)));
  rg.relative_tolerance = r.number("region.relative_tolerance", rg.relative_tolerance);
  rg.initial_radius = r.number("region.initial_radius", rg.initial_radius);
  rg.max_radius = r.number("region.max_radius", rg.max_radius);
  rg.box_samples = static_cast<int>(described_integer(r, "region.box_samples", rg.box_samples));
  rg.max_run_steps = described_integer(r, "region.max_run_steps", rg.max_run_steps);
  run.optimize = read_optimize_settings(r);
  return run;
}

/// Comment blocks of a text, by line number (1-based): `above[l]` is the block directly above
/// line l; `trailing[l]` is a block that ends at a blank line and follows line l (the last
/// non-comment line before it), so it belongs after l.
struct CommentBlocks {
  std::vector<std::string> above, trailing;
};

CommentBlocks comment_blocks(std::string_view text) {
  std::vector<std::string> lines{""};  // line 0 unused
  std::istringstream in{std::string(text)};
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  CommentBlocks out{std::vector<std::string>(lines.size()), std::vector<std::string>(lines.size())};
  std::string block;
  std::size_t last_content = 0;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    const auto first = l.find_first_not_of(" \t");
    if (first != std::string::npos && l[first] == '#') {
      block += l.substr(first) + "\n";
      continue;
    }
    if (first == std::string::npos) {  // blank: a pending block trails the last content line
      if (!block.empty() && last_content > 0) out.trailing[last_content] += block;
    } else {
      out.above[i] = block;
      last_content = i;
    }
    block.clear();
  }
  return out;
}

/// A preset's layer: its notes are about its own values.
bool preset_source(const std::string& source) { return source.rfind("preset:", 0) == 0; }

/// The comments of every table and key of the layers (the last layer's wins, like values).
/// A trailing block is stored under "<key>#after".  A key that a later layer sets without a
/// comment of its own loses the earlier layer's note (that note was about another value): it is
/// "set in <that layer>".  `pinned` receives the keys whose note is a preset's note about the
/// value the preset sets.
std::map<std::string, std::string> collect_comments(const TomlReader& r, const std::vector<ConfigurationText>& texts,
                                                    std::set<std::string>& pinned) {
  std::map<std::string, std::string> out;
  for (std::size_t li = 0; li < r.layers().size(); ++li) {
    const CommentBlocks blocks = comment_blocks(texts[li].text);
    auto line_of = [&](const toml::node& node) -> std::size_t {
      const auto line = node.source().begin.line;
      return line > 0 && line < blocks.above.size() ? line : 0;
    };
    // The file's leading comment: the comment block that ends at the first blank line
    // (without the line the writer adds itself).
    if (li == 0) {
      std::istringstream in{texts[li].text};
      std::string head;
      for (std::string line; std::getline(in, line) && !line.empty() && line[0] == '#';)
        if (line.rfind(kWriterHeader, 0) != 0) head += line + "\n";
      out[""] = head;
    }
    auto visit = [&](auto&& self, const toml::table& t, const std::string& prefix) -> void {
      for (auto&& [k, node] : t) {
        const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
        const std::size_t line = line_of(node);
        std::string above = line ? blocks.above[line] : std::string();
        if (li == 0 && prefix.empty()) {  // the leading comment is not the first table's
          if (!out[""].empty() && above.rfind(out[""], 0) == 0) above = above.substr(out[""].size());
        }
        const std::string name = node.is_table() ? "[" + key + "]" : key;
        const bool value = !node.is_table() || node.as_table()->is_inline();
        if (!above.empty()) {
          out[name] = above;
          if (value && preset_source(r.layers()[li].source)) pinned.insert(name);
          else pinned.erase(name);
        } else if (value && li > 0 && out.count(name)) {
          out[name] = "# set in " + r.layers()[li].source + "\n";
          out.erase(name + "#after");
          pinned.erase(name);
        }
        const std::size_t end = node.source().end.line;  // a multi-line value ends below its key
        if (!node.is_table() && end > 0 && end < blocks.trailing.size() && !blocks.trailing[end].empty())
          out[name + "#after"] = blocks.trailing[end];
        if (node.is_table() && !node.as_table()->is_inline()) self(self, *node.as_table(), key);
      }
    };
    visit(visit, r.layers()[li].root, "");
  }
  return out;
}

/// The fingerprints show-config writes below a pinned note: a note whose value (or, for the
/// description and the notes, whose model) has changed since is dropped, and the key is the
/// user's ("set in FILE"); a stale description or list of notes is dropped with a warning.
void check_fingerprints(const TomlReader& r, Configuration& c) {
  // The description and notes a preset sets are about its model.
  for (const char* key : {"scenario.description", "scenario.notes"})
    if (const auto layer = r.layer_of(key); layer && preset_source(r.layers()[*layer].source))
      c.pinned_comments.insert(key);
  std::optional<std::map<std::string, std::string>> values;
  std::optional<std::string> model;
  for (auto it = c.comments.begin(); it != c.comments.end();) {
    const std::string name = it->first;
    std::string& text = it->second;
    std::string_view marker;
    std::size_t at = std::string::npos;
    for (std::string_view m : {kValueMarker, kModelMarker})
      if (const std::size_t p = text.rfind(std::string(m)); p != std::string::npos && (p == 0 || text[p - 1] == '\n')) {
        marker = m;
        at = p;
      }
    if (at == std::string::npos) {
      ++it;
      continue;
    }
    const std::size_t end = text.find(')', at);
    const std::string recorded = text.substr(at + marker.size(), end == std::string::npos ? 0 : end - at - marker.size());
    text.erase(at, text.find('\n', at) == std::string::npos ? std::string::npos : text.find('\n', at) - at + 1);
    const std::string key = name.front() == '[' ? name.substr(1, name.size() - 2) : name;
    std::string current;
    if (marker == kModelMarker) {
      if (!model) model = model_fingerprint(c);
      current = *model;
    } else {
      if (!values) values = written_values(c);
      const auto v = values->find(key);
      current = v == values->end() ? std::string() : value_fingerprint(v->second);
    }
    const auto layer = r.layer_of(key);
    const std::string where = layer ? r.layers()[*layer].source : std::string("the configuration");
    if (recorded == current) {
      c.pinned_comments.insert(name);
    } else {
      c.pinned_comments.erase(name);
      if (marker == kModelMarker) {
        if (key == "scenario.notes" && !c.scenario.notes.empty()) {
          c.scenario.notes.clear();
          c.warnings.push_back(fmt::format("{}: scenario.notes: written for another model (plant or sja values changed "
                                           "since): dropped, not repeated in reports",
                                           r.where(key)));
        }
        if (key == "scenario.description" && !c.scenario.description.empty()) {
          c.scenario.description.clear();
          c.warnings.push_back(fmt::format("{}: scenario.description: written for another model (plant or sja values "
                                           "changed since): dropped",
                                           r.where(key)));
        }
      }
      text = "# set in " + where + " (the note copied with it was about another value)\n";
    }
    if (text.empty()) it = c.comments.erase(it);
    else ++it;
  }
}

/// Keys of the reference input that its kind does not use: with kind = "zero" the input is 0
/// whatever its amplitude, frequency, phase and step time.  Only keys set in the layer of the
/// kind or a later one: a file that sets kind = "zero" over a preset's sine is not warned about
/// the preset's amplitude.
std::vector<std::string> unused_key_warnings(const TomlReader& r, const Scenario& s) {
  std::vector<std::string> out;
  if (s.reference.input.kind != ReferenceInput::Kind::Zero) return out;
  const auto kind_layer = r.layer_of("reference.input.kind");
  if (!kind_layer) return out;
  const ReferenceInput& in = s.reference.input;
  for (const auto& [key, v] : {std::pair{"reference.input.amplitude", in.amplitude},
                               std::pair{"reference.input.frequency", in.frequency},
                               std::pair{"reference.input.phase", in.phase},
                               std::pair{"reference.input.step_time", in.step_time}}) {
    const auto layer = r.layer_of(key);
    if (layer && *layer >= *kind_layer)
      out.push_back(fmt::format("{}: {} = {}: not used with reference.input.kind = \"zero\" (the reference input is 0)",
                                r.where(key), key, format_value(v)));
  }
  return out;
}

}  // namespace

Configuration parse_configuration(const std::vector<ConfigurationText>& texts) {
  if (texts.empty()) throw InputError("configuration", "no configuration text given");
  std::vector<TomlReader::Layer> layers;
  for (const ConfigurationText& t : texts) layers.push_back(TomlReader::parse(t.text, t.source));
  const TomlReader r(std::move(layers));
  Configuration c;
  c.scenario = read_scenario(r);
  c.run = read_run_settings(r);
  r.reject_unknown_keys();
  validate_scenario(c.scenario, [&](const std::string& key) { return r.where(key); });
  // Run settings: the message names the file that sets the offending key (or the last one).
  try {
    c.run.validate("");
  } catch (const InputError& e) {
    const std::string what = e.what();
    const std::string key = what.substr(0, what.find(' '));
    throw InputError(r.where(key), what);
  }
  c.comments = collect_comments(r, texts, c.pinned_comments);
  check_fingerprints(r, c);
  for (std::string& w : unused_key_warnings(r, c.scenario)) c.warnings.push_back(std::move(w));
  c.imports = r.imports();
  // show-config writes the values themselves (a complete, self-contained configuration) and
  // says above each where it came from.
  for (const ArrayImport& imp : c.imports) {
    std::string& note = c.comments[imp.key];
    std::string line = fmt::format("from {}{} (sha256 {})", imp.file, imp.name.empty() ? "" : ", array '" + imp.name + "'",
                                   imp.sha256);
    for (char& ch : line)  // a comment line cannot hold control characters
      if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ch = '?';
    note += "# " + line + "\n";
  }
  return c;
}

Configuration parse_configuration(std::string_view text, const std::string& source) {
  return parse_configuration({ConfigurationText{std::string(text), source}});
}

ConfigurationText read_configuration_file(const std::string& path) {
  if (path == "-") {
    std::string text{std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>()};
    if (std::cin.bad()) throw InputError("<stdin>", "read error");
    return {std::move(text), "<stdin>"};
  }
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a directory, not a scenario file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path, "read error");
  return {buffer.str(), path};
}

ConfigurationText preset_layer(std::string_view name) {
  return {std::string(preset_text(name)), "preset:" + std::string(name)};
}

Configuration load_configuration(std::string_view preset, const std::vector<std::string>& files) {
  std::vector<ConfigurationText> layers;
  if (!preset.empty() || files.empty()) layers.push_back(preset_layer(preset.empty() ? kDefaultPreset : preset));
  for (const std::string& f : files) layers.push_back(read_configuration_file(f));
  return parse_configuration(layers);
}

Configuration load_preset_configuration(std::string_view name) { return parse_configuration({preset_layer(name)}); }

Scenario load_preset(std::string_view name) { return load_preset_configuration(name).scenario; }

Scenario load_scenario_file(const std::string& path) { return parse_configuration({read_configuration_file(path)}).scenario; }

Scenario parse_scenario(std::string_view text, const std::string& source) {
  return parse_configuration(text, source).scenario;
}

}  // namespace sjacert
