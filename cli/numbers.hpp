#pragma once
/// Numbers on the command line, read exactly at their type in one place.
///
/// CLI11 converts with strtoull/strtoll in base 0 and strtold: "-1" becomes 2^64 − 1 for an
/// unsigned option, "010" is octal, "0x10" hexadecimal, an out-of-range integer saturates, and a
/// double goes through long double (rounded twice).  Here instead:
///  - an integer is a decimal literal, an optional sign and digits only (no exponent, no
///    prefix), within its option's range;
///  - a number is a finite decimal floating literal whose value is zero or a normal double: an
///    overflow, an underflow to zero and a subnormal (below 2.2e-308 in magnitude, where the
///    digits given are not the number used) are refused, never silently changed.
/// `exact_numbers(app)` (called once, after every command is registered) adds these checks to
/// every integer and number option and hands CLI11 a text it converts without loss (the
/// decimal integer without leading zeros; 17 significant digits where strtold would round
/// a double differently).  Ranges stay on each option:
/// `integer_in` for integers, CLI::Range and kFinite (or a check of its own) for numbers.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace sjacert::cli {

/// The value of a decimal integer literal, or nullopt with the reason in `why`.
std::optional<std::int64_t> parse_integer(const std::string& text, std::string* why = nullptr);
/// The value of a finite decimal number that is zero or normal, or nullopt with the reason.
std::optional<double> parse_number(const std::string& text, std::string* why = nullptr);

/// An integer literal within [min, max]; the message names the value and the range.  The
/// description (shown by --help) defaults to "[min, max]".
CLI::Validator integer_in(std::int64_t min, std::int64_t max, std::string description = "");
/// Seeds: [0, 2^63 − 1], the range of the configuration's seeds (TOML integers are 64-bit
/// signed), so that every seed given on the command line can be written back to a file.
inline constexpr std::int64_t kMaxSeed = std::numeric_limits<std::int64_t>::max();
CLI::Validator seed_range();

/// Adds the exact-literal checks to every integer and number option of `app` and of its
/// commands (see above).
void exact_numbers(CLI::App& app);

}  // namespace sjacert::cli
