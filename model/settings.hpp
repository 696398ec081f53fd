#pragma once
/// Every configuration key described once: its name, type, default, range, unit and one line
/// of documentation.
///
/// The description drives `sjacert init` (the template's comments), the README's configuration
/// table (`sjacert show-config --settings-table` prints it; a test fails when the README
/// differs) and a test that checks it against the reader, the writer and the validation: every
/// key the writer writes is described, every default is the one the reader fills in, every
/// choice is one the reader accepts, and a value just outside every stated range is refused
/// with a message that names the key.

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <utility>

namespace sjacert {

enum class SettingType {
  String,
  StringList,
  Boolean,
  Integer,
  Number,
  Choice,       ///< a string from a fixed list (`choices`)
  Vector,       ///< n or m entries
  VectorOrNumber,  ///< n or m entries, or one number for all
  Matrix,
  InlineTable,  ///< reference.input
  Pair,         ///< [min, max]
  IntegerList,  ///< controller.state_order
};

/// The range a number (or every entry of a vector) must lie in: lo < v or lo ≤ v, v < hi or v ≤ hi.
struct SettingRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = true, hi_open = true;

  bool bounded() const { return lo > -std::numeric_limits<double>::infinity() || hi < std::numeric_limits<double>::infinity(); }
  /// The integers in the range, [first, second] (a bound beyond 64 bits: the int64 limit).
  std::pair<std::int64_t, std::int64_t> integer_bounds() const;
  /// "> 0", ">= 1", "(0, 1]", "[0, 1)", or "" for any finite value.
  std::string text() const;
};

struct SettingDescription {
  std::string_view key;   ///< "simulation.step"
  SettingType type = SettingType::Number;
  /// The shape: "n" (one per state), "m" (one per array), "n×n", "n×m", "m×n", or "".
  std::string_view shape;
  /// The default as the writer writes it, "required", or a phrase ("B", "the estimates", "absent").
  std::string_view default_value;
  SettingRange range;
  std::string_view choices;  ///< for Choice: "\"rk4\", \"dp54\""
  std::string_view unit;     ///< "s", "deg", "V·deg", "" (dimensionless or the state's unit)
  std::string_view doc;      ///< one line, in the words of the tool (no citations)
};

/// Every key of a configuration, in the order of `show-config`.
std::span<const SettingDescription> settings();

/// The description of `key`, or nullptr.
const SettingDescription* find_setting(std::string_view key);
/// The integers the described integer setting `key` may take (the reader reads it in these;
/// throws std::logic_error for a key that is not a described integer).
std::pair<std::int64_t, std::int64_t> integer_setting_bounds(std::string_view key);

/// "number", "integer", "vector (m)", "matrix (n×m)", "one of \"rk4\", \"dp54\"", ...
std::string type_text(const SettingDescription& s);

/// The README's configuration table (Markdown, one row per key).
std::string settings_table_markdown();

}  // namespace sjacert
