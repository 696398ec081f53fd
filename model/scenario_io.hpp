#pragma once
/// Loading scenarios from TOML (files or the embedded presets) and writing them back.
///
/// Every validation failure throws InputError naming the source and the TOML key, e.g.
/// `bantam.toml: gains.k_s: expected 3 entries (one per state), got 2`.

#include <string>
#include <string_view>
#include <vector>

#include "model/scenario.hpp"

namespace sjacert {

struct PresetInfo {
  std::string name;
  std::string description;
};

/// Names and one-line descriptions of the presets compiled into the binary.
std::vector<PresetInfo> preset_list();

/// The TOML text of an embedded preset; throws InputError for an unknown name.
std::string_view preset_text(std::string_view name);

/// Parse and validate a scenario from TOML text; `source` names it in messages.
Scenario parse_scenario(std::string_view toml_text, const std::string& source);

/// Load a scenario from a TOML file.
Scenario load_scenario_file(const std::string& path);

/// Load an embedded preset.
Scenario load_preset(std::string_view name);

/// The fully resolved scenario as TOML (every default made explicit); parse_scenario of the
/// result gives the same scenario back.
std::string scenario_to_toml(const Scenario& scenario);

/// Re-validate a scenario built or modified in code (the same checks as parse_scenario).
void validate_scenario(const Scenario& scenario);

}  // namespace sjacert
