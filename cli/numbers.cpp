#include "cli/numbers.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <system_error>

#include <fmt/format.h>

namespace sjacert::cli {

namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }

/// An optional sign and decimal digits, nothing else.
bool integer_literal(const std::string& t) {
  std::size_t i = (!t.empty() && (t[0] == '-' || t[0] == '+')) ? 1 : 0;
  if (i == t.size()) return false;
  for (; i < t.size(); ++i)
    if (!is_digit(t[i])) return false;
  return true;
}

/// [sign] (digits [. [digits]] | . digits) [(e|E) [sign] digits]: the decimal floating literal.
bool number_literal(const std::string& t) {
  std::size_t i = (!t.empty() && (t[0] == '-' || t[0] == '+')) ? 1 : 0;
  std::size_t mantissa = 0;
  while (i < t.size() && is_digit(t[i])) ++i, ++mantissa;
  if (i < t.size() && t[i] == '.') {
    ++i;
    while (i < t.size() && is_digit(t[i])) ++i, ++mantissa;
  }
  if (mantissa == 0) return false;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '-' || t[i] == '+')) ++i;
    const std::size_t start = i;
    while (i < t.size() && is_digit(t[i])) ++i;
    if (i == start) return false;
  }
  return i == t.size();
}

std::string quoted(const std::string& t) { return "'" + t + "'"; }

}  // namespace

std::optional<std::int64_t> parse_integer(const std::string& text, std::string* why) {
  auto fail = [&](std::string reason) -> std::optional<std::int64_t> {
    if (why) *why = std::move(reason);
    return std::nullopt;
  };
  if (!integer_literal(text))
    return fail(fmt::format("{} is not an integer (decimal digits with an optional sign; no exponent, no "
                            "fraction)",
                            quoted(text)));
  const char* first = text.data() + (text[0] == '+' ? 1 : 0);
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(first, text.data() + text.size(), v);
  if (ec == std::errc::result_out_of_range || end != text.data() + text.size())
    return fail(fmt::format("{} is outside the 64-bit integer range [{}, {}]", text,
                            std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max()));
  return v;
}

std::optional<double> parse_number(const std::string& text, std::string* why) {
  auto fail = [&](std::string reason) -> std::optional<double> {
    if (why) *why = std::move(reason);
    return std::nullopt;
  };
  if (!number_literal(text)) {
    // from_chars would read "inf" and "nan"; they are refused as such (CLI11 ranges let NaN through).
    const std::string lower = CLI::detail::to_lower(text);
    if (lower.find("inf") != std::string::npos || lower.find("nan") != std::string::npos)
      return fail(fmt::format("{} is not a finite number", quoted(text)));
    return fail(fmt::format("{} is not a number", quoted(text)));
  }
  const char* first = text.data() + (text[0] == '+' ? 1 : 0);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(first, text.data() + text.size(), v);
  // from_chars reports both an overflow and an underflow to zero as out of range; the
  // literal's exponent tells which.
  if (ec == std::errc::result_out_of_range) {
    const auto e = text.find_first_of("eE");
    const bool negative_exponent = e != std::string::npos && e + 1 < text.size() && text[e + 1] == '-';
    return fail(negative_exponent ? fmt::format("{} is too small to be represented (it would become 0; give 0 for zero)",
                                                text)
                                  : fmt::format("{} is too large to be represented as a double", text));
  }
  if (ec != std::errc() || end != text.data() + text.size()) return fail(fmt::format("{} is not a number", quoted(text)));
  if (std::fpclassify(v) == FP_SUBNORMAL)
    return fail(fmt::format("{} is below the smallest normal double ({:g}) in magnitude: a subnormal keeps only "
                            "some of its digits (give 0 for zero)",
                            text, std::numeric_limits<double>::min()));
  return v;
}

CLI::Validator integer_in(std::int64_t min, std::int64_t max, std::string description) {
  if (description.empty()) description = fmt::format("[{}, {}]", min, max);
  return CLI::Validator(
      [min, max](const std::string& text) -> std::string {
        std::string why;
        const auto v = parse_integer(text, &why);
        // An integer beyond 64 bits is outside [min, max] too: say so with the range.
        if (!v && !integer_literal(text)) return why;
        if (!v || *v < min || *v > max) return fmt::format("{} must be an integer in [{}, {}]", text, min, max);
        return std::string();
      },
      description, "INTEGER_RANGE");
}

CLI::Validator seed_range() { return integer_in(0, kMaxSeed, "[0, 2^63-1]"); }

void exact_numbers(CLI::App& app) {
  // CLI11 runs transforms before the option's checks, so the text these leave is what the
  // checks (integer_in, CLI::Range, kFinite, number_below...) and the conversion see.
  for (CLI::Option* opt : app.get_options()) {
    const std::string type = opt->get_type_name();
    const std::string base = type.substr(0, type.find(':'));
    bool ranged = false;
    try {
      ranged = opt->get_validator("INTEGER_RANGE") != nullptr;
    } catch (const CLI::OptionNotFound&) {
    }
    if (base == "INT" || base == "UINT") {
      const bool is_unsigned = base == "UINT";
      opt->transform(CLI::Validator(
          [is_unsigned, ranged](std::string& text) -> std::string {
            std::string why;
            const auto v = parse_integer(text, &why);
            if (!v) {
              // Beyond 64 bits: integer_in names the option's own range.
              return ranged && integer_literal(text) ? std::string() : why;
            }
            if (is_unsigned && *v < 0 && !ranged) return fmt::format("{} must not be negative", text);
            text = std::to_string(*v);  // no octal "010", no "+"
            return std::string();
          },
          "", "EXACT_INTEGER"));
    } else if (base == "FLOAT") {
      opt->transform(CLI::Validator(
          [](std::string& text) -> std::string {
            std::string why;
            const auto v = parse_number(text, &why);
            if (!v) return why;
            // CLI11 converts with strtold and then to double, rounding twice; where that gives
            // another double, hand it 17 significant digits, which it converts exactly (their
            // error, at most 0.45 of a double's ulp, stays far from the midpoint between two
            // doubles, while long double's rounding moves it by at most 2^-11 ulp).
            if (static_cast<double>(std::strtold(text.c_str(), nullptr)) != *v) text = fmt::format("{:.17g}", *v);
            return std::string();
          },
          "", "EXACT_NUMBER"));
    }
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) exact_numbers(*sub);
}

}  // namespace sjacert::cli
