// The settings description (model/settings.hpp) against the reader, the writer, the validation
// and the README: each is checked independently of the description's own text.
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <toml++/toml.h>

#include "model/input_error.hpp"
#include "model/scenario_io.hpp"
#include "model/scenario_template.hpp"
#include "model/settings.hpp"
#include "support/setting_layers.hpp"

#include <Eigen/SVD>

using namespace sjacert;
using namespace sjacert::testing;

namespace {

/// Every leaf key of a TOML table, dotted ("reference.input.kind").
void leaves(const toml::table& t, const std::string& prefix, std::set<std::string>& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = v.as_table()) leaves(*sub, key, out);
    else out.insert(key);
  }
}

/// Equal TOML values (numbers compared as doubles: 20 and 20.0 are the same default).
bool same(const toml::node& a, const toml::node& b) {
  if (a.is_number() && b.is_number()) return a.value<double>() == b.value<double>();
  if (a.is_string() && b.is_string()) return a.value<std::string>() == b.value<std::string>();
  if (a.is_boolean() && b.is_boolean()) return a.value<bool>() == b.value<bool>();
  if (a.is_array() && b.is_array()) {
    const toml::array &x = *a.as_array(), &y = *b.as_array();
    if (x.size() != y.size()) return false;
    for (std::size_t i = 0; i < x.size(); ++i)
      if (!same(*x.get(i), *y.get(i))) return false;
    return true;
  }
  return false;
}

}  // namespace

TEST_CASE("every key the writer writes is described once", "[settings]") {
  std::set<std::string> described;
  for (const SettingDescription& s : settings()) {
    INFO(s.key);
    CHECK(described.insert(std::string(s.key)).second);
    CHECK(!s.doc.empty());
  }
  for (const std::string& preset : {std::string("bantam"), std::string("bantam-b33")}) {
    const toml::table written = toml::parse(configuration_to_toml(load_preset_configuration(preset)));
    std::set<std::string> keys;
    leaves(written, "", keys);
    for (const std::string& k : keys) {
      INFO(preset << ": " << k);
      CHECK(described.count(k) == 1);
    }
  }
}

TEST_CASE("every described key is one the reader knows", "[settings]") {
  for (const SettingDescription& s : settings()) {
    INFO(s.key);
    // A value of no type any key accepts: the reader must complain about the value, not the key.
    const std::string message = parse_error(layer(std::string(s.key), "{ not_a_value = 1 }"));
    CHECK(message.find(std::string(s.key)) != std::string::npos);
    CHECK(message.find("unknown key") == std::string::npos);
  }
}

TEST_CASE("every literal default is the one the reader fills in", "[settings]") {
  const Configuration c = parse_configuration(kMinimalScenario, "minimal.toml");
  const toml::table written = toml::parse(configuration_to_toml(c));
  int compared = 0;
  for (const SettingDescription& s : settings()) {
    // A default that is a phrase ("required", "B", "absent ...") is not a TOML literal.
    if (s.default_value.empty()) continue;
    toml::table value;
    try {
      value = toml::parse("v = " + std::string(s.default_value));
    } catch (const toml::parse_error&) {
      continue;
    }
    INFO(s.key << " = " << s.default_value);
    const toml::node_view<const toml::node> got = written.at_path(s.key);
    REQUIRE(got.node() != nullptr);
    const toml::node& want = *value.get("v");
    // One number for all entries: each entry of the written vector.
    if (s.type == SettingType::VectorOrNumber && want.is_number() && got.is_array()) {
      for (const toml::node& entry : *got.as_array()) CHECK(same(entry, want));
    } else {
      CHECK(same(*got.node(), want));
    }
    ++compared;
  }
  CHECK(compared > 50);
}

TEST_CASE("every listed choice is accepted and no other", "[settings]") {
  for (const SettingDescription& s : settings()) {
    if (s.type != SettingType::Choice) continue;
    INFO(s.key);
    std::vector<std::string> listed;
    for (std::size_t p = s.choices.find('"'); p != std::string_view::npos; p = s.choices.find('"', p)) {
      const std::size_t e = s.choices.find('"', p + 1);
      listed.emplace_back(s.choices.substr(p, e - p + 1));
      p = e + 1;
    }
    REQUIRE(!listed.empty());
    for (const std::string& v : listed) CHECK(parse_error(layer(std::string(s.key), v)).empty());
    // The reader's own list of choices, from its refusal of a value that is none of them.
    const std::string refusal = parse_error(layer(std::string(s.key), "\"no_such_choice\""));
    REQUIRE(!refusal.empty());
    const std::string expected = refusal.substr(refusal.rfind("(expected") + 1);
    int quoted_in_refusal = 0;
    for (char ch : expected) quoted_in_refusal += ch == '"' ? 1 : 0;
    for (const std::string& v : listed) CHECK(expected.find(v.substr(1, v.size() - 2)) != std::string::npos);
    // Every choice of the reader is listed: the refusal names as many values as the description.
    std::size_t names = 0;
    for (std::size_t p = 0; (p = expected.find_first_of("\"'", p)) != std::string::npos; ++p) ++names;
    if (names > 0) CHECK(names / 2 == listed.size());
    (void)quoted_in_refusal;
  }
}

TEST_CASE("a value just outside a stated range is refused naming the key", "[settings]") {
  int checked = 0;
  for (const SettingDescription& s : settings()) {
    if (!numeric(s) || !s.range.bounded()) continue;
    std::vector<double> outside;
    const bool integer = s.type == SettingType::Integer;
    if (s.range.lo > -1e300) outside.push_back(s.range.lo_open ? s.range.lo : s.range.lo - (integer ? 1.0 : 0.5));
    if (s.range.hi < 1e300) outside.push_back(s.range.hi_open ? s.range.hi : s.range.hi + (integer ? 1.0 : 0.01));
    const std::string key(s.key);
    for (double v : outside) {
      std::string extra = layer(key, literal(s, number_literal(s, v)));
      // The two halves of an asymmetric box go together: the partner gets a valid value.
      for (const auto& [half, partner] : {std::pair{"_minus", "_plus"}, std::pair{"_plus", "_minus"}})
        if (key.size() > std::string(half).size() && key.ends_with(half))
          extra += key.substr(key.find('.') + 1, key.size() - key.find('.') - 1 - std::string(half).size()) + partner +
                   " = [0.1]\n";
      INFO(key << " = " << v << "\n" << extra);
      const std::string message = parse_error(extra);
      CHECK(!message.empty());
      CHECK(message.find(key) != std::string::npos);
      ++checked;
    }
  }
  CHECK(checked > 40);
}

TEST_CASE("the README's configuration table is the description's", "[settings]") {
  std::ifstream in(SJACERT_SOURCE_DIR "/README.md");
  REQUIRE(in);
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string readme = buffer.str();
  const std::string begin = "<!-- settings table: sjacert show-config --settings-table -->\n";
  const std::string end = "<!-- end of settings table -->";
  const std::size_t b = readme.find(begin), e = readme.find(end);
  REQUIRE(b != std::string::npos);
  REQUIRE(e != std::string::npos);
  // On a difference: sjacert show-config --settings-table prints the table to paste.
  CHECK(readme.substr(b + begin.size(), e - b - begin.size()) == settings_table_markdown());
}

TEST_CASE("init: a template of every shape reads back, explains every key and cites no source", "[settings][init]") {
  for (const auto& [n, m] : {std::pair{1, 1}, std::pair{1, 3}, std::pair{2, 2}, std::pair{3, 4}, std::pair{6, 12}}) {
    INFO(n << " states, " << m << " arrays");
    const std::string text = configuration_to_toml(scenario_template(n, m));
    const Configuration c = parse_configuration(text, "template.toml");
    CHECK(c.scenario.A.rows() == n);
    CHECK(c.scenario.B.cols() == m);
    // B_hat has rank n (the reader refuses a rank-deficient one; checked here from the SVD).
    CHECK(Eigen::JacobiSVD<Eigen::MatrixXd>(c.scenario.B_hat).rank() == n);
    // Every key written has its description above it.
    const toml::table written = toml::parse(text);
    std::set<std::string> keys;
    leaves(written, "", keys);
    for (const std::string& k : keys) {
      if (k.rfind("reference.input.", 0) == 0) continue;  // one inline table, one comment
      INFO(k);
      const SettingDescription* d = find_setting(k);
      REQUIRE(d != nullptr);
      CHECK(text.find(std::string(d->doc)) != std::string::npos);
    }
    for (const char* citation : {"the paper", "Section", "eq.", "Table", "bantam", "ASSUMPTION", "(55)", "(53)"}) {
      INFO(citation);
      CHECK(text.find(citation) == std::string::npos);
    }
  }
  CHECK_THROWS_AS(scenario_template(3, 2), InputError);
  CHECK_THROWS_AS(scenario_template(0, 1), InputError);
}
