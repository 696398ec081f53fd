#pragma once
/// One name table per enum, used by the TOML reader and writer, the text reports and JSON.
///
/// Protocol.  For an enum E of sjacert, a function `enum_names(E)` found by argument-dependent
/// lookup returns its table: an array of (value, name) pairs, one per enumerator.  Names are
/// stable identifiers (lower case, underscores): they are what configuration files and JSON
/// contain, so renaming one is an interface change.  Prose belongs in messages, not here.
///
///     enum class Integrator { Rk4, DormandPrince54 };
///     inline constexpr std::array<std::pair<Integrator, std::string_view>, 2> kIntegratorNames{
///         {{Integrator::Rk4, "rk4"}, {Integrator::DormandPrince54, "dp54"}}};
///     constexpr const auto& enum_names(Integrator) { return kIntegratorNames; }
///
/// The table needs nothing but the standard library, so model/ and solvers/ declare theirs
/// beside the enum; the generic functions below (and the JSON conversion in
/// reports/json_util.hpp) work for every enum that has one.

#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

namespace sjacert {

template <class E>
concept NamedEnum = std::is_enum_v<E> && requires(E e) { enum_names(e); };

/// The identifier of `value` ("?" only for a value outside its table, which cannot be built
/// from the configuration).
template <NamedEnum E>
constexpr std::string_view to_string(E value) {
  for (const auto& [v, name] : enum_names(value))
    if (v == value) return name;
  return "?";
}

/// The enumerator named `name`, or nullopt.
template <NamedEnum E>
constexpr std::optional<E> enum_from_string(std::string_view name) {
  for (const auto& [v, n] : enum_names(E{}))
    if (n == name) return v;
  return std::nullopt;
}

/// "a, b or c": the accepted names, for error messages.
template <NamedEnum E>
std::string enum_choices() {
  const auto& table = enum_names(E{});
  std::string out;
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (i > 0) out += i + 1 == table.size() ? " or " : ", ";
    out += table[i].second;
  }
  return out;
}

}  // namespace sjacert
