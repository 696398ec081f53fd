#pragma once
/// Internal to reports/ (not installed): the JSON and TOML forms of numbers; the text forms are
/// model/number_text.hpp, which every report and every library message uses.
#include <string>
#include <string_view>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "model/number_text.hpp"

namespace sjacert {

/// A value read from a JSON document as text: "n/a" for null and NaN, "yes"/"no" for booleans,
/// integers exactly, other numbers with `digits` significant digits (an infinity, which only a
/// document built in memory can hold, as fmt writes it: "inf"), a string's own text, and the
/// JSON of anything else.
std::string format_json_value(const nlohmann::json& v, int digits = 6);

/// A TOML float that reads back to the same double ("1.0", "0.1", "1e-07"; inf and nan as TOML
/// spells them).
std::string toml_number(double v);
/// "[a, b, c]" of toml_number entries.
std::string toml_vector(const Eigen::VectorXd& v);

}  // namespace sjacert
