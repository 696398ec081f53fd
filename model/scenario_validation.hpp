#pragma once
/// The checks of a scenario that the TOML schema cannot express (sizes against n and m,
/// signs, ranks), with messages that name the file providing each key.

#include <functional>
#include <string>

#include "model/scenario.hpp"

namespace sjacert {

/// Maps a key ("gains.k_s[1]") to where its value came from ("my.toml:52").
using KeyLocator = std::function<std::string(const std::string& key)>;

/// Throws InputError "<where>: <key> = <value>: <constraint>" for the first violation.
void validate_scenario(const Scenario& scenario, const KeyLocator& where);

}  // namespace sjacert
