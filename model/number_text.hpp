#pragma once
/// How sjacert writes a number as text, for every report and every message: one place, so that
/// the text, table, CSV and HTML renderings and the library's verdict messages agree on digits
/// and on what NaN and ±∞ read as.  (reports/number_format.hpp adds the JSON and TOML forms.)
#include <string>
#include <string_view>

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

}  // namespace sjacert
