#pragma once
/// Levenshtein distance, for "did you mean" suggestions (configuration keys, commands, options).

#include <cstddef>
#include <string_view>

namespace sjacert {

/// The fewest single-character insertions, deletions and substitutions that turn a into b.
std::size_t edit_distance(std::string_view a, std::string_view b);

}  // namespace sjacert
