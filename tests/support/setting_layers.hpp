#pragma once
/// Configuration layers that set one key, and the reader's verdict on them: the reader as the
/// second method against which the settings description (model/settings.hpp) and the flags
/// made from it are checked.

#include <string>

#include <fmt/format.h>

#include "model/input_error.hpp"
#include "model/scenario_io.hpp"
#include "model/settings.hpp"

namespace sjacert::testing {

/// The smallest scenario the reader accepts: n = m = 1, only the required keys.
inline const std::string kMinimalScenario = R"(
[plant]
A = [[-1.0]]
B = [[1.0]]
[sja]
theta1_hat = [30.0]
theta2_hat = [15.0]
[reference]
A_m = [[-2.0]]
B_m = [1.0]
[gust]
U_ds = 1.0
H = 10.0
V0 = 20.0
direction = [1.0]
[gains]
k_s = [1.0]
beta = [1.0]
gamma = 1.0
)";

/// A layer that sets `key` to the TOML literal `value` (a dotted key under its table).
inline std::string layer(const std::string& key, const std::string& value) {
  const auto dot = key.find('.');
  return fmt::format("[{}]\n{} = {}\n", key.substr(0, dot), key.substr(dot + 1), value);
}

/// The error message of parsing the minimal scenario with `extra` on top, or "" when accepted.
inline std::string parse_error(const std::string& extra) {
  try {
    parse_configuration({{kMinimalScenario, "minimal.toml"}, {extra, "extra.toml"}});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

inline bool numeric(const SettingDescription& s) {
  return s.type == SettingType::Number || s.type == SettingType::Integer || s.type == SettingType::Vector ||
         s.type == SettingType::VectorOrNumber;
}

/// A TOML literal of the setting's type holding `v` (a one-entry array for a vector: n = m = 1).
inline std::string literal(const SettingDescription& s, const std::string& v) {
  return s.type == SettingType::Vector || s.type == SettingType::VectorOrNumber ? "[" + v + "]" : v;
}

/// `v` as a TOML number of the setting's type (an integer setting: the integer; 2^63 and above:
/// 2^63, one beyond the largest TOML integer).
inline std::string number_literal(const SettingDescription& s, double v) {
  if (s.type == SettingType::Integer) {
    if (v >= 9.2e18) return "9223372036854775808";
    return fmt::format("{}", static_cast<long long>(v));
  }
  return fmt::format("{:.17g}", v).find_first_of(".e") == std::string::npos ? fmt::format("{:.17g}.0", v)
                                                                            : fmt::format("{:.17g}", v);
}

}  // namespace sjacert::testing
