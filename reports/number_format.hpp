#pragma once
/// Internal to reports/ (not installed): how every report writes a number.  One place, so that
/// the text, table, CSV and HTML renderings agree on digits and on what NaN and ±∞ read as.
#include <string>
#include <string_view>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

namespace sjacert {

/// How a report writes NaN, +∞ and −∞.
struct NonFiniteNames {
  std::string_view nan;
  std::string_view plus_inf;
  std::string_view minus_inf;
};
/// Text reports: "n/a" (a value that was not computed or is undefined), "+inf", "-inf".
inline constexpr NonFiniteNames kTextNonFinite{"n/a", "+inf", "-inf"};
/// Table and CSV cells (the region report): "-", "inf", "-inf".
inline constexpr NonFiniteNames kCellNonFinite{"-", "inf", "-inf"};

/// v with `digits` significant digits, printf's %g (fmt "{:.Ng}"); non-finite values named as
/// `names` says.
std::string format_number(double v, int digits = 6, const NonFiniteNames& names = kTextNonFinite);

/// The shortest decimal that reads back to the same double (fmt "{}"), for data cells.
std::string format_shortest(double v, const NonFiniteNames& names = kTextNonFinite);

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
