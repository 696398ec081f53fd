#include "model/toml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include <fmt/format.h>

#include "model/input_error.hpp"
#include "model/validation.hpp"

namespace sjacert {

namespace {

/// "a.b[3]" → "a.b".
std::string strip_index(const std::string& key) {
  const auto bracket = key.find('[');
  return bracket == std::string::npos ? key : key.substr(0, bracket);
}

std::string parent_of(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? std::string() : key.substr(0, dot);
}

/// The schema entry nearest to `key` among those with the same parent (or among the tables,
/// for a table), when it is close enough to be a plausible typo.
std::optional<std::string> nearest(const std::set<std::string>& candidates, const std::string& key) {
  std::optional<std::string> best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  const std::string parent = parent_of(key);
  for (const std::string& c : candidates) {
    if (parent_of(c) != parent) continue;
    const std::size_t d = edit_distance(key, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  const std::size_t leaf = key.size() - parent.size();
  // Accept up to a third of the leaf's length in edits (at least 2): "horizn" → "horizon".
  if (best && best_d <= std::max<std::size_t>(2, leaf / 3)) return best;
  return std::nullopt;
}

/// "  [gust]  # c" → "gust"; "[[a.b]]" → "a.b"; not a header → "".
std::string table_header(std::string_view line) {
  const auto first = line.find_first_not_of(" \t");
  if (first == std::string_view::npos || line[first] != '[') return {};
  const bool array = line.substr(first, 2) == "[[";
  const auto open = first + (array ? 2 : 1);
  const auto close = line.find(']', open);
  if (close == std::string_view::npos) return {};
  std::string name(line.substr(open, close - open));
  name.erase(std::remove_if(name.begin(), name.end(), [](char c) { return c == ' ' || c == '\t' || c == '"'; }), name.end());
  return name;
}

/// The dotted keys assigned before `column` of one line, outside strings: "input = { kind = ..., amplitude = " →
/// {"input", "amplitude"} (inline tables nest).
std::vector<std::string> keys_before(std::string_view line, std::size_t column) {
  std::vector<std::string> stack, keys;
  std::string last;
  std::size_t token_start = 0;
  char quote = 0;
  for (std::size_t i = 0; i < line.size() && i + 1 < column; ++i) {
    const char c = line[i];
    if (quote) {
      if (c == quote) quote = 0;
      continue;
    }
    if (c == '"' || c == '\'') quote = c;
    else if (c == '#') break;
    else if (c == '{') {
      stack.push_back(last);
      token_start = i + 1;
    } else if (c == '}') {
      if (!stack.empty()) stack.pop_back();
    } else if (c == ',') {
      token_start = i + 1;
    } else if (c == '=') {
      std::string key(line.substr(token_start, i - token_start));
      key.erase(std::remove_if(key.begin(), key.end(), [](char ch) { return ch == ' ' || ch == '\t' || ch == '"'; }), key.end());
      last = key;
      keys = stack;
      keys.push_back(key);
    }
  }
  return keys;
}

}  // namespace

std::string TomlReader::key_at(std::string_view text, std::size_t line, std::size_t column) {
  std::string table, key;
  std::size_t number = 1, from = 0;
  while (from <= text.size() && number <= line) {
    const auto end = std::min(text.find('\n', from), text.size());
    const std::string_view l = text.substr(from, end - from);
    if (const std::string header = table_header(l); !header.empty()) {
      table = header;
      key.clear();
    } else {
      // A value continued from an earlier line (a multi-line array) belongs to that line's key.
      const std::vector<std::string> keys = keys_before(l, number == line ? column : l.size() + 1);
      if (!keys.empty()) {
        key.clear();
        for (const std::string& k : keys) key += (key.empty() ? "" : ".") + k;
      }
    }
    from = end + 1;
    ++number;
  }
  if (key.empty()) return {};
  return table.empty() ? key : table + "." + key;
}

TomlReader::TomlReader(std::vector<Layer> layers) : layers_(std::move(layers)) {}

TomlReader::Layer TomlReader::parse(std::string_view text, std::string source) {
  try {
    return Layer{source, toml::parse(text, source)};
  } catch (const toml::parse_error& e) {
    const auto& at = e.source().begin;
    const std::string_view description = e.description();
    // toml++ reads every integer as int64: a larger one (a seed above 2^63 - 1, say) is its
    // parse error, which names neither key nor range; say both.
    constexpr std::string_view kTooLarge = "' is not representable in 64 bits";
    const auto end = description.find(kTooLarge);
    const auto open = end == std::string_view::npos || end == 0 ? std::string_view::npos : description.rfind('\'', end - 1);
    if (open != std::string_view::npos) {
      const std::string key = key_at(text, at.line, at.column);
      throw InputError(fmt::format("{}:{}: {}", source, at.line, key.empty() ? std::string("(value)") : key),
                       fmt::format("{} is outside the range of a TOML integer [{}, {}]", description.substr(open + 1, end - open - 1),
                                   std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max()));
    }
    throw InputError(fmt::format("{}:{}:{}", source, at.line, at.column),
                     std::string("malformed TOML: ") + std::string(description));
  }
}

std::pair<const toml::node*, std::size_t> TomlReader::find(const std::string& key) const {
  for (std::size_t i = layers_.size(); i-- > 0;)
    if (const toml::node* node = layers_[i].root.at_path(key).node()) return {node, i};
  return {nullptr, 0};
}

bool TomlReader::has(const std::string& key) const {
  schema_.insert(key);
  return find(key).first != nullptr;
}

void TomlReader::declare(std::initializer_list<std::string> keys) const {
  for (const std::string& k : keys) schema_.insert(k);
}

std::optional<std::size_t> TomlReader::layer_of(const std::string& key) const {
  const auto [node, layer] = find(strip_index(key));
  if (!node) return std::nullopt;
  return layer;
}

std::string TomlReader::source_of(const std::string& key) const {
  const auto [node, layer] = find(strip_index(key));
  if (!node) return layers_.empty() ? std::string() : layers_.back().source;
  return layers_[layer].source;
}

std::string TomlReader::where(const std::string& key) const {
  const auto [node, layer] = find(strip_index(key));
  if (!node) return layers_.empty() ? std::string() : layers_.back().source;
  const auto line = node->source().begin.line;
  std::string at = line > 0 ? fmt::format("{}:{}", layers_[layer].source, line) : layers_[layer].source;
  // A value taken from an array file: name the file too.
  for (const ArrayImport& imp : imports_)
    if (imp.key == strip_index(key))
      at += imp.name.empty() ? fmt::format(" ({})", imp.file) : fmt::format(" ({}, array '{}')", imp.file, imp.name);
  return at;
}

void TomlReader::fail(const std::string& key, const std::string& what) const {
  std::string message = what;
  if (what == "missing key") {
    // A near miss among the keys actually written in the key's table.
    const std::string parent = parent_of(key);
    std::set<std::string> present;
    for (const Layer& l : layers_) {
      const toml::node* t = parent.empty() ? &l.root : l.root.at_path(parent).node();
      if (const toml::table* tab = t ? t->as_table() : nullptr)
        for (auto&& [k, v] : *tab) present.insert(parent.empty() ? std::string(k.str()) : parent + "." + std::string(k.str()));
    }
    if (const auto near = nearest(present, key))
      message += fmt::format(" (did you mean to write '{}' for '{}' at {}?)", *near, key, where(*near));
  }
  throw InputError(where(key) + ": " + key, message);
}

double TomlReader::to_number(const toml::node& node, const std::string& key) const {
  std::optional<double> v;
  if (auto f = node.value_exact<double>()) v = *f;
  else if (auto i = node.value_exact<std::int64_t>()) v = static_cast<double>(*i);
  if (!v) fail(key, "expected a number");
  if (!std::isfinite(*v)) fail(key, "value is not finite");
  return *v;
}

Eigen::VectorXd TomlReader::to_vector(const toml::node& node, const std::string& key, Eigen::Index size) const {
  const toml::array* arr = node.as_array();
  if (!arr || arr->empty()) fail(key, "expected a non-empty array of numbers");
  if (size >= 0 && static_cast<Eigen::Index>(arr->size()) != size)
    fail(key, fmt::format("expected {} entries, got {}", size, arr->size()));
  Eigen::VectorXd out(static_cast<Eigen::Index>(arr->size()));
  for (std::size_t i = 0; i < arr->size(); ++i)
    out(static_cast<Eigen::Index>(i)) = to_number(*arr->get(i), fmt::format("{}[{}]", key, i));
  return out;
}

double TomlReader::number(const std::string& key) const {
  schema_.insert(key);
  const toml::node* node = find(key).first;
  if (!node) fail(key, "missing key");
  return to_number(*node, key);
}

double TomlReader::number(const std::string& key, double fallback) const {
  return has(key) ? number(key) : fallback;
}

double TomlReader::positive(const std::string& key) const {
  const double v = number(key);
  if (!(v > 0.0)) fail(key, format_value(v) + " must be positive");
  return v;
}

double TomlReader::positive(const std::string& key, double fallback) const {
  return has(key) ? positive(key) : fallback;
}

std::int64_t TomlReader::integer(const std::string& key, std::int64_t fallback, std::int64_t min,
                                 std::int64_t max) const {
  if (!has(key)) return fallback;
  const toml::node* node = find(key).first;
  const auto v = node->value_exact<std::int64_t>();
  if (!v) fail(key, "expected an integer");
  if (*v < min || *v > max) fail(key, fmt::format("{} must lie in [{}, {}]", *v, min, max));
  return *v;
}

std::vector<std::int64_t> TomlReader::integers(const std::string& key, Eigen::Index size, std::int64_t min,
                                               std::int64_t max) const {
  schema_.insert(key);
  const toml::node* node = find(key).first;
  if (!node) fail(key, "missing key");
  const toml::array* arr = node->as_array();
  if (!arr || arr->empty()) fail(key, "expected a non-empty array of integers");
  if (static_cast<Eigen::Index>(arr->size()) != size) fail(key, fmt::format("expected {} entries, got {}", size, arr->size()));
  std::vector<std::int64_t> out;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const std::string k = fmt::format("{}[{}]", key, i);
    const auto v = arr->get(i)->value_exact<std::int64_t>();
    if (!v) fail(k, "expected an integer");
    if (*v < min || *v > max) fail(k, fmt::format("{} must lie in [{}, {}]", *v, min, max));
    out.push_back(*v);
  }
  return out;
}

bool TomlReader::boolean(const std::string& key, bool fallback) const {
  if (!has(key)) return fallback;
  if (auto v = find(key).first->value_exact<bool>()) return *v;
  fail(key, "expected true or false");
}

std::string TomlReader::string(const std::string& key, const std::string& fallback) const {
  if (!has(key)) return fallback;
  if (auto v = find(key).first->value_exact<std::string>()) return *v;
  fail(key, "expected a string");
}

std::vector<std::string> TomlReader::strings(const std::string& key) const {
  if (!has(key)) return {};
  const toml::array* arr = find(key).first->as_array();
  if (!arr) fail(key, "expected an array of strings");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const auto v = arr->get(i)->value_exact<std::string>();
    if (!v) fail(fmt::format("{}[{}]", key, i), "expected a string");
    out.push_back(*v);
  }
  return out;
}

Eigen::VectorXd TomlReader::vector(const std::string& key, Eigen::Index size) const {
  schema_.insert(key);
  const auto [node, layer] = find(key);
  if (!node) fail(key, "missing key");
  if (const toml::table* ref = node->as_table()) {
    // A file reference: a 1-D array, one column or one row.
    const Eigen::MatrixXd m = imported(*ref, layer, key);
    if (m.cols() != 1 && m.rows() != 1) fail(key, fmt::format("expected a vector, got {}x{}", m.rows(), m.cols()));
    const Eigen::VectorXd v = m.cols() == 1 ? Eigen::VectorXd(m.col(0)) : Eigen::VectorXd(m.row(0).transpose());
    if (size >= 0 && v.size() != size) fail(key, fmt::format("expected {} entries, got {}", size, v.size()));
    return v;
  }
  return to_vector(*node, key, size);
}

Eigen::VectorXd TomlReader::vector_or_scalar(const std::string& key, Eigen::Index size) const {
  schema_.insert(key);
  const toml::node* node = find(key).first;
  if (!node) fail(key, "missing key");
  if (node->is_number()) return Eigen::VectorXd::Constant(size, to_number(*node, key));
  return to_vector(*node, key, size);
}

Eigen::MatrixXd TomlReader::imported(const toml::table& ref, std::size_t layer, const std::string& key) const {
  schema_.insert(key + ".file");
  schema_.insert(key + ".name");
  const toml::node* file = ref.get("file");
  const toml::node* name = ref.get("name");
  if (!file || !file->is_string()) fail(key, "expected an array, or a table { file = \"...\", name = \"...\" }");
  if (name && !name->is_string()) fail(key + ".name", "expected a string");
  for (auto&& [k, v] : ref)
    if (k.str() != "file" && k.str() != "name")
      fail(key + "." + std::string(k.str()), "unknown key of an array file reference (file, name)");
  ArrayImport imp;
  imp.key = key;
  imp.file = std::string(*file->value<std::string>());
  imp.name = name ? std::string(*name->value<std::string>()) : std::string();
  // Relative to the directory of the file that holds the reference (a preset or standard
  // input: the working directory).
  const std::string& source = layers_[layer].source;
  std::filesystem::path p(imp.file);
  if (p.is_relative() && source.rfind("preset:", 0) != 0 && source != "<stdin>")
    p = std::filesystem::path(source).parent_path() / p;
  imp.path = p.string();
  const ArrayFile a = read_array_file(imp.path, imp.name, where(key) + ": " + key);
  imp.format = a.format;
  imp.sha256 = a.sha256;
  imports_.push_back(imp);
  // where(key) names the file and the array from here on.
  for (Eigen::Index i = 0; i < a.values.rows(); ++i)
    for (Eigen::Index j = 0; j < a.values.cols(); ++j) {
      const double v = a.values(i, j);
      if (!std::isfinite(v)) fail(key, fmt::format("entry ({}, {}) is not finite", i, j));
      if (std::abs(v) > kMaxInputMagnitude)
        fail(key, fmt::format("entry ({}, {}) = {:g} exceeds {:g} in magnitude", i, j, v, kMaxInputMagnitude));
    }
  return a.values;
}

Eigen::MatrixXd TomlReader::matrix(const std::string& key, Eigen::Index rows, Eigen::Index cols) const {
  schema_.insert(key);
  const auto [node, layer] = find(key);
  if (!node) fail(key, "missing key");
  if (const toml::table* ref = node->as_table()) {
    const Eigen::MatrixXd m = imported(*ref, layer, key);
    if ((rows >= 0 && m.rows() != rows) || (cols >= 0 && m.cols() != cols))
      fail(key, fmt::format("expected {}x{}, got {}x{}", rows >= 0 ? std::to_string(rows) : "n",
                            cols >= 0 ? std::to_string(cols) : "m", m.rows(), m.cols()));
    return m;
  }
  const toml::array* outer = node->as_array();
  if (!outer || outer->empty()) fail(key, "expected a matrix as an array of rows");
  if (rows >= 0 && static_cast<Eigen::Index>(outer->size()) != rows)
    fail(key, fmt::format("expected {} rows, got {}", rows, outer->size()));
  Eigen::MatrixXd out;
  for (std::size_t i = 0; i < outer->size(); ++i) {
    const std::string row_key = fmt::format("{}[{}]", key, i);
    const Eigen::VectorXd row = to_vector(*outer->get(i), row_key, cols);
    if (i == 0) {
      cols = row.size();
      out.resize(static_cast<Eigen::Index>(outer->size()), cols);
    } else if (row.size() != cols) {
      fail(row_key, fmt::format("expected {} columns, got {}", cols, row.size()));
    }
    out.row(static_cast<Eigen::Index>(i)) = row.transpose();
  }
  return out;
}

void TomlReader::reject_unknown_keys() const {
  std::set<std::string> tables;
  for (const std::string& k : schema_)
    for (std::string p = parent_of(k); !p.empty(); p = parent_of(p)) tables.insert(p);
  // Depth-first over each layer in document order of the tables.
  for (const Layer& layer : layers_) {
    auto visit = [&](auto&& self, const toml::table& t, const std::string& prefix) -> void {
      for (auto&& [k, node] : t) {
        const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
        if (node.is_table() && tables.count(key)) {
          self(self, *node.as_table(), key);
          continue;
        }
        if (!node.is_table() && schema_.count(key)) continue;
        const auto line = node.source().begin.line;
        std::set<std::string> candidates = node.is_table() ? tables : schema_;
        candidates.insert(tables.begin(), tables.end());
        const auto near = nearest(candidates, key);
        throw InputError(line > 0 ? fmt::format("{}:{}", layer.source, line) : layer.source,
                         fmt::format("{}: unknown {}{}", key, node.is_table() ? "table" : "key",
                                     near ? fmt::format(" (did you mean '{}'?)", *near) : std::string()));
      }
    };
    visit(visit, layer.root, "");
  }
}

std::string TomlReader::sources() const {
  std::string out;
  for (const Layer& l : layers_) out += (out.empty() ? "" : " + ") + l.source;
  return out;
}

}  // namespace sjacert
