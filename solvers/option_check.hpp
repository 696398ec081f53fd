#pragma once
/// The check behind the solvers' options validate(): a field out of its range throws
/// std::invalid_argument "<Options>.<field> = <value>: <constraint>".  A solver's options are set
/// by the code that calls it, never read from a user's file (analysis/ checks what it takes from
/// one, naming the setting), so a refusal here is an error of that code, not bad input.
/// Internal to solvers/.

#include <stdexcept>
#include <string_view>

#include <fmt/format.h>

namespace sjacert::option_check {

/// Throws unless `holds` (pass a comparison: NaN makes it false).
inline void require(bool holds, std::string_view options, std::string_view field, double value,
                    std::string_view constraint) {
  if (!holds) throw std::invalid_argument(fmt::format("{}.{} = {}: {}", options, field, value, constraint));
}

}  // namespace sjacert::option_check
