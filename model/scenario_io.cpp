#include "model/scenario_io.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>

#include "model/allocation.hpp"
#include "model/input_error.hpp"

namespace sjacert {

namespace detail {
extern const std::pair<std::string_view, std::string_view> kPresets[];
extern const std::size_t kPresetCount;
}  // namespace detail

namespace {

/// Reads typed values out of a toml table and reports problems as "source: key: reason".
class Reader {
 public:
  Reader(const toml::table& root, std::string source) : root_(root), source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(source_ + ": " + key, what);
  }

  const toml::node* find(const std::string& key) const {
    return root_.at_path(key).node();
  }

  bool has(const std::string& key) const { return find(key) != nullptr; }

  double number(const std::string& key) const {
    const toml::node* node = find(key);
    if (!node) fail(key, "missing key");
    return to_number(*node, key);
  }

  double number(const std::string& key, double fallback) const {
    return has(key) ? number(key) : fallback;
  }

  double positive(const std::string& key, double fallback) const {
    const double v = number(key, fallback);
    if (!(v > 0.0)) fail(key, fmt_value(v) + " must be positive");
    return v;
  }

  double positive(const std::string& key) const {
    const double v = number(key);
    if (!(v > 0.0)) fail(key, fmt_value(v) + " must be positive");
    return v;
  }

  std::int64_t integer(const std::string& key, std::int64_t fallback) const {
    const toml::node* node = find(key);
    if (!node) return fallback;
    if (auto v = node->value_exact<std::int64_t>()) return *v;
    fail(key, "expected an integer");
  }

  bool boolean(const std::string& key, bool fallback) const {
    const toml::node* node = find(key);
    if (!node) return fallback;
    if (auto v = node->value_exact<bool>()) return *v;
    fail(key, "expected true or false");
  }

  std::string string(const std::string& key, const std::string& fallback) const {
    const toml::node* node = find(key);
    if (!node) return fallback;
    if (auto v = node->value_exact<std::string>()) return *v;
    fail(key, "expected a string");
  }

  /// A vector of exactly `size` numbers (size < 0: any non-empty length).
  Eigen::VectorXd vector(const std::string& key, Eigen::Index size) const {
    const toml::node* node = find(key);
    if (!node) fail(key, "missing key");
    return to_vector(*node, key, size);
  }

  /// A vector, or one number broadcast to `size` entries.
  Eigen::VectorXd vector_or_scalar(const std::string& key, Eigen::Index size) const {
    const toml::node* node = find(key);
    if (!node) fail(key, "missing key");
    if (node->is_number()) return Eigen::VectorXd::Constant(size, to_number(*node, key));
    return to_vector(*node, key, size);
  }

  Eigen::MatrixXd matrix(const std::string& key, Eigen::Index rows, Eigen::Index cols) const {
    const toml::node* node = find(key);
    if (!node) fail(key, "missing key");
    const toml::array* outer = node->as_array();
    if (!outer || outer->empty()) fail(key, "expected a matrix as an array of rows");
    if (rows >= 0 && static_cast<Eigen::Index>(outer->size()) != rows)
      fail(key, "expected " + std::to_string(rows) + " rows, got " + std::to_string(outer->size()));
    Eigen::MatrixXd out;
    for (std::size_t i = 0; i < outer->size(); ++i) {
      const std::string row_key = key + "[" + std::to_string(i) + "]";
      Eigen::VectorXd row = to_vector(*outer->get(i), row_key, cols);
      if (i == 0) {
        cols = row.size();
        out.resize(static_cast<Eigen::Index>(outer->size()), cols);
      } else if (row.size() != cols) {
        fail(row_key, "expected " + std::to_string(cols) + " columns, got " +
                          std::to_string(row.size()));
      }
      out.row(static_cast<Eigen::Index>(i)) = row.transpose();
    }
    return out;
  }

  static std::string fmt_value(double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
  }

 private:
  double to_number(const toml::node& node, const std::string& key) const {
    std::optional<double> v;
    if (auto f = node.value_exact<double>()) v = *f;
    else if (auto i = node.value_exact<std::int64_t>()) v = static_cast<double>(*i);
    if (!v) fail(key, "expected a number");
    if (!std::isfinite(*v)) fail(key, "value is not finite");
    return *v;
  }

  Eigen::VectorXd to_vector(const toml::node& node, const std::string& key,
                            Eigen::Index size) const {
    const toml::array* arr = node.as_array();
    if (!arr || arr->empty()) fail(key, "expected a non-empty array of numbers");
    if (size >= 0 && static_cast<Eigen::Index>(arr->size()) != size)
      fail(key, "expected " + std::to_string(size) + " entries, got " + std::to_string(arr->size()));
    Eigen::VectorXd out(static_cast<Eigen::Index>(arr->size()));
    for (std::size_t i = 0; i < arr->size(); ++i)
      out(static_cast<Eigen::Index>(i)) =
          to_number(*arr->get(i), key + "[" + std::to_string(i) + "]");
    return out;
  }

  const toml::table& root_;
  std::string source_;
};

ReferenceInput::Kind reference_kind(const Reader& r, const std::string& key) {
  const std::string kind = r.string(key, "sine");
  if (kind == "sine") return ReferenceInput::Kind::Sine;
  if (kind == "step") return ReferenceInput::Kind::Step;
  if (kind == "zero") return ReferenceInput::Kind::Zero;
  r.fail(key, "unknown kind '" + kind + "' (expected sine, step or zero)");
}

const char* reference_kind_name(ReferenceInput::Kind kind) {
  switch (kind) {
    case ReferenceInput::Kind::Sine: return "sine";
    case ReferenceInput::Kind::Step: return "step";
    case ReferenceInput::Kind::Zero: return "zero";
  }
  return "zero";
}

void require_positive_entries(const std::string& source, const std::string& key,
                              const Eigen::VectorXd& v, bool allow_zero) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const bool ok = allow_zero ? v(i) >= 0.0 : v(i) > 0.0;
    if (!ok || !std::isfinite(v(i)))
      throw InputError(source + ": " + key + "[" + std::to_string(i) + "]",
                       Reader::fmt_value(v(i)) + (allow_zero ? " must be non-negative"
                                                             : " must be positive"));
  }
}

void require_size(const std::string& source, const std::string& key, Eigen::Index got,
                  Eigen::Index want, const char* what) {
  if (got != want)
    throw InputError(source + ": " + key, "expected " + std::to_string(want) + " " + what +
                                              ", got " + std::to_string(got));
}

void require_finite(const std::string& source, const std::string& key, const Eigen::MatrixXd& M) {
  if (!M.allFinite()) throw InputError(source + ": " + key, "contains a value that is not finite");
}

toml::array to_toml_array(const Eigen::VectorXd& v) {
  toml::array a;
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

toml::array to_toml_matrix(const Eigen::MatrixXd& M) {
  toml::array rows;
  for (Eigen::Index i = 0; i < M.rows(); ++i) rows.push_back(to_toml_array(M.row(i).transpose()));
  return rows;
}

}  // namespace

void validate_scenario(const Scenario& s) {
  const std::string& src = s.source;
  const Eigen::Index n = s.A.rows();
  if (n == 0 || s.A.cols() != n)
    throw InputError(src + ": plant.A", "must be a non-empty square matrix");
  require_finite(src, "plant.A", s.A);
  require_size(src, "plant.B", s.B.rows(), n, "rows (one per state)");
  require_finite(src, "plant.B", s.B);
  const Eigen::Index m = s.B.cols();
  require_size(src, "plant.B_hat", s.B_hat.rows(), n, "rows");
  require_size(src, "plant.B_hat", s.B_hat.cols(), m, "columns");
  require_finite(src, "plant.B_hat", s.B_hat);

  const std::pair<const char*, const Eigen::VectorXd*> sja[] = {
      {"sja.theta1_hat", &s.theta_hat.theta1}, {"sja.theta2_hat", &s.theta_hat.theta2},
      {"sja.theta1", &s.theta_true.theta1},    {"sja.theta2", &s.theta_true.theta2}};
  for (const auto& [key, v] : sja) {
    require_size(src, key, v->size(), m, "entries (one per SJA array)");
    require_positive_entries(src, key, *v, false);
  }

  if (!(s.controller.epsilon_sat > 0.0))
    throw InputError(src + ": controller.epsilon_sat", "must be positive");
  for (Eigen::Index i = 0; i < m; ++i)
    if (!(s.theta_hat.theta2(i) > s.controller.epsilon_sat))
      throw InputError(src + ": sja.theta2_hat[" + std::to_string(i) + "]",
                       Reader::fmt_value(s.theta_hat.theta2(i)) +
                           " must exceed controller.epsilon_sat = " +
                           Reader::fmt_value(s.controller.epsilon_sat) +
                           " (guard (6) would clip u_d below zero)");

  if (s.reference.A_m.rows() != n || s.reference.A_m.cols() != n)
    throw InputError(src + ": reference.A_m", "expected an n×n matrix, n = " + std::to_string(n));
  require_finite(src, "reference.A_m", s.reference.A_m);
  require_size(src, "reference.B_m", s.reference.B_m.size(), n, "entries");
  require_finite(src, "reference.B_m", s.reference.B_m);

  if (s.gust.enabled) {
    require_size(src, "gust.direction", s.gust.direction.size(), n, "entries");
    require_finite(src, "gust.direction", s.gust.direction);
  }

  require_size(src, "gains.k_s", s.gains.k_s.size(), n, "entries (one per state)");
  require_positive_entries(src, "gains.k_s", s.gains.k_s, false);
  require_size(src, "gains.beta", s.gains.beta.size(), n, "entries (one per state)");
  require_positive_entries(src, "gains.beta", s.gains.beta, true);
  if (!(s.gains.gamma > 0.0)) throw InputError(src + ": gains.gamma", "must be positive");

  if (s.controller.allocation) {
    const Eigen::MatrixXd& K = *s.controller.allocation;
    if (K.rows() != m || K.cols() != n)
      throw InputError(src + ": controller.allocation",
                       "expected an m×n matrix (" + std::to_string(m) + "×" + std::to_string(n) + ")");
    require_finite(src, "controller.allocation", K);
  } else {
    allocation_matrix(s);  // throws for a rank-deficient B_hat
  }

  require_size(src, "uncertainty.theta1_deviation", s.uncertainty.theta1_deviation.size(), m,
               "entries");
  require_size(src, "uncertainty.theta2_deviation", s.uncertainty.theta2_deviation.size(), m,
               "entries");
  for (const auto& [key, v] : {std::pair{"uncertainty.theta1_deviation", &s.uncertainty.theta1_deviation},
                               std::pair{"uncertainty.theta2_deviation", &s.uncertainty.theta2_deviation}}) {
    require_positive_entries(src, key, *v, true);
    for (Eigen::Index i = 0; i < v->size(); ++i)
      if (!((*v)(i) < 1.0))
        throw InputError(src + ": " + key + "[" + std::to_string(i) + "]",
                         "a relative deviation must be below 1 (100 %) to keep θ positive");
  }

  require_size(src, "initial.x0", s.x0.size(), n, "entries");
  require_finite(src, "initial.x0", s.x0);
  require_size(src, "initial.xm0", s.xm0.size(), n, "entries");
  require_finite(src, "initial.xm0", s.xm0);

  const SimulationSettings& sim = s.simulation;
  const std::pair<const char*, double> positives[] = {
      {"simulation.horizon", sim.horizon},         {"simulation.step", sim.step},
      {"simulation.abs_tol", sim.abs_tol},         {"simulation.rel_tol", sim.rel_tol},
      {"simulation.min_step", sim.min_step},       {"simulation.record_interval", sim.record_interval},
      {"simulation.divergence_bound", sim.divergence_bound},
      {"montecarlo.converged_tolerance", s.montecarlo.converged_tolerance}};
  for (const auto& [key, v] : positives)
    if (!(v > 0.0) || !std::isfinite(v))
      throw InputError(src + ": " + key, Reader::fmt_value(v) + " must be positive");
  if (sim.step > sim.horizon)
    throw InputError(src + ": simulation.step", "must not exceed simulation.horizon");
  if (!(s.montecarlo.tail_fraction > 0.0 && s.montecarlo.tail_fraction <= 1.0))
    throw InputError(src + ": montecarlo.tail_fraction", "must lie in (0, 1]");
  if (s.montecarlo.cases < 1) throw InputError(src + ": montecarlo.cases", "must be at least 1");
}

Scenario parse_scenario(std::string_view text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw InputError(source + ":" + std::to_string(where.line) + ":" + std::to_string(where.column),
                     std::string("malformed TOML: ") + std::string(e.description()));
  }
  const Reader r(root, source);
  Scenario s;
  s.source = source;
  s.name = r.string("scenario.name", "unnamed");
  s.description = r.string("scenario.description", "");
  s.state_units = r.string("scenario.state_units", s.state_units);

  s.A = r.matrix("plant.A", -1, -1);
  const Eigen::Index n = s.A.rows();
  if (s.A.cols() != n) r.fail("plant.A", "must be square, got " + std::to_string(n) + "×" +
                                            std::to_string(s.A.cols()));
  s.B = r.matrix("plant.B", n, -1);
  const Eigen::Index m = s.B.cols();
  s.B_hat = r.has("plant.B_hat") ? r.matrix("plant.B_hat", n, m) : s.B;

  s.theta_hat.theta1 = r.vector("sja.theta1_hat", m);
  s.theta_hat.theta2 = r.vector("sja.theta2_hat", m);
  s.theta_true.theta1 = r.has("sja.theta1") ? r.vector("sja.theta1", m) : s.theta_hat.theta1;
  s.theta_true.theta2 = r.has("sja.theta2") ? r.vector("sja.theta2", m) : s.theta_hat.theta2;

  s.reference.A_m = r.matrix("reference.A_m", n, n);
  s.reference.B_m = r.vector("reference.B_m", n);
  ReferenceInput& in = s.reference.input;
  in.kind = reference_kind(r, "reference.input.kind");
  in.amplitude = r.number("reference.input.amplitude", 1.0);
  in.frequency = r.number("reference.input.frequency", 1.0);
  in.phase = r.number("reference.input.phase", 0.0);
  in.step_time = r.number("reference.input.step_time", 0.0);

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

  s.controller.epsilon_sat = r.positive("controller.epsilon_sat", 1.0);
  const std::string sign = r.string("controller.mu1_sign", "convergent");
  if (sign == "convergent") s.controller.mu1_sign = Mu1Sign::Convergent;
  else if (sign == "paper") s.controller.mu1_sign = Mu1Sign::Paper;
  else r.fail("controller.mu1_sign", "unknown value '" + sign + "' (expected convergent or paper)");
  if (r.has("controller.allocation")) s.controller.allocation = r.matrix("controller.allocation", m, n);

  s.uncertainty.theta1_deviation = r.has("uncertainty.theta1_deviation")
                                       ? r.vector_or_scalar("uncertainty.theta1_deviation", m)
                                       : Eigen::VectorXd::Zero(m);
  s.uncertainty.theta2_deviation = r.has("uncertainty.theta2_deviation")
                                       ? r.vector_or_scalar("uncertainty.theta2_deviation", m)
                                       : Eigen::VectorXd::Zero(m);

  s.x0 = r.has("initial.x0") ? r.vector("initial.x0", n) : Eigen::VectorXd::Zero(n);
  s.xm0 = r.has("initial.xm0") ? r.vector("initial.xm0", n) : Eigen::VectorXd::Zero(n);

  SimulationSettings& sim = s.simulation;
  sim.horizon = r.number("simulation.horizon", sim.horizon);
  const std::string integrator = r.string("simulation.integrator", "rk4");
  if (integrator == "rk4") sim.integrator = Integrator::Rk4;
  else if (integrator == "dp54") sim.integrator = Integrator::DormandPrince54;
  else r.fail("simulation.integrator", "unknown integrator '" + integrator + "' (expected rk4 or dp54)");
  sim.step = r.number("simulation.step", sim.step);
  sim.abs_tol = r.number("simulation.abs_tol", sim.abs_tol);
  sim.rel_tol = r.number("simulation.rel_tol", sim.rel_tol);
  sim.min_step = r.number("simulation.min_step", sim.min_step);
  sim.record_interval = r.number("simulation.record_interval", sim.record_interval);
  sim.divergence_bound = r.number("simulation.divergence_bound", sim.divergence_bound);

  MonteCarloSettings& mc = s.montecarlo;
  mc.cases = static_cast<int>(r.integer("montecarlo.cases", mc.cases));
  const std::int64_t seed = r.integer("montecarlo.seed", static_cast<std::int64_t>(mc.seed));
  if (seed < 0) r.fail("montecarlo.seed", "must be non-negative");
  mc.seed = static_cast<std::uint64_t>(seed);
  mc.tail_fraction = r.number("montecarlo.tail_fraction", mc.tail_fraction);
  mc.converged_tolerance = r.number("montecarlo.converged_tolerance", mc.converged_tolerance);

  validate_scenario(s);
  return s;
}

Scenario load_scenario_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a directory, not a scenario file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path, "read error");
  return parse_scenario(buffer.str(), path);
}

std::vector<PresetInfo> preset_list() {
  std::vector<PresetInfo> out;
  for (std::size_t i = 0; i < detail::kPresetCount; ++i) {
    const Scenario s = parse_scenario(detail::kPresets[i].second,
                                      "preset:" + std::string(detail::kPresets[i].first));
    out.push_back({std::string(detail::kPresets[i].first), s.description});
  }
  return out;
}

std::string_view preset_text(std::string_view name) {
  std::string known;
  for (std::size_t i = 0; i < detail::kPresetCount; ++i) {
    if (detail::kPresets[i].first == name) return detail::kPresets[i].second;
    known += (i ? ", " : "") + std::string(detail::kPresets[i].first);
  }
  throw InputError("--preset", "unknown preset '" + std::string(name) + "' (known: " + known + ")");
}

Scenario load_preset(std::string_view name) {
  return parse_scenario(preset_text(name), "preset:" + std::string(name));
}

std::string scenario_to_toml(const Scenario& s) {
  toml::table root;
  root.insert("scenario", toml::table{{"name", s.name}, {"description", s.description},
                                      {"state_units", s.state_units}});
  toml::table plant{{"A", to_toml_matrix(s.A)}, {"B", to_toml_matrix(s.B)},
                    {"B_hat", to_toml_matrix(s.B_hat)}};
  root.insert("plant", std::move(plant));
  root.insert("sja", toml::table{{"theta1_hat", to_toml_array(s.theta_hat.theta1)},
                                 {"theta2_hat", to_toml_array(s.theta_hat.theta2)},
                                 {"theta1", to_toml_array(s.theta_true.theta1)},
                                 {"theta2", to_toml_array(s.theta_true.theta2)}});
  const ReferenceInput& in = s.reference.input;
  root.insert("reference",
              toml::table{{"A_m", to_toml_matrix(s.reference.A_m)},
                          {"B_m", to_toml_array(s.reference.B_m)},
                          {"input", toml::table{{"kind", reference_kind_name(in.kind)},
                                                {"amplitude", in.amplitude},
                                                {"frequency", in.frequency},
                                                {"phase", in.phase},
                                                {"step_time", in.step_time}}}});
  toml::table gust{{"enabled", s.gust.enabled}};
  if (s.gust.enabled) {
    gust.insert("U_ds", s.gust.U_ds);
    gust.insert("H", s.gust.H);
    gust.insert("V0", s.gust.V0);
    gust.insert("onset", s.gust.onset);
    gust.insert("direction", to_toml_array(s.gust.direction));
  }
  root.insert("gust", std::move(gust));
  root.insert("gains", toml::table{{"k_s", to_toml_array(s.gains.k_s)},
                                   {"beta", to_toml_array(s.gains.beta)},
                                   {"gamma", s.gains.gamma}});
  toml::table controller{
      {"epsilon_sat", s.controller.epsilon_sat},
      {"mu1_sign", s.controller.mu1_sign == Mu1Sign::Paper ? "paper" : "convergent"}};
  if (s.controller.allocation) controller.insert("allocation", to_toml_matrix(*s.controller.allocation));
  root.insert("controller", std::move(controller));
  root.insert("uncertainty",
              toml::table{{"theta1_deviation", to_toml_array(s.uncertainty.theta1_deviation)},
                          {"theta2_deviation", to_toml_array(s.uncertainty.theta2_deviation)}});
  root.insert("initial", toml::table{{"x0", to_toml_array(s.x0)}, {"xm0", to_toml_array(s.xm0)}});
  const SimulationSettings& sim = s.simulation;
  root.insert("simulation",
              toml::table{{"horizon", sim.horizon},
                          {"integrator", sim.integrator == Integrator::Rk4 ? "rk4" : "dp54"},
                          {"step", sim.step},
                          {"abs_tol", sim.abs_tol},
                          {"rel_tol", sim.rel_tol},
                          {"min_step", sim.min_step},
                          {"record_interval", sim.record_interval},
                          {"divergence_bound", sim.divergence_bound}});
  root.insert("montecarlo",
              toml::table{{"cases", static_cast<std::int64_t>(s.montecarlo.cases)},
                          {"seed", static_cast<std::int64_t>(s.montecarlo.seed)},
                          {"tail_fraction", s.montecarlo.tail_fraction},
                          {"converged_tolerance", s.montecarlo.converged_tolerance}});
  std::ostringstream out;
  out << "# Fully resolved scenario '" << s.name << "' (from " << s.source << ").\n";
  out << root << "\n";
  return out.str();
}

}  // namespace sjacert
