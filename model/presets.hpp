#pragma once
/// The scenarios compiled into the binary (model/presets/*.toml, embedded at build time).

#include <string>
#include <string_view>
#include <vector>

namespace sjacert {

struct PresetInfo {
  std::string name;
  std::string description;
};

/// Names and one-line descriptions of the embedded presets.
std::vector<PresetInfo> preset_list();

/// The TOML text of an embedded preset; throws InputError for an unknown name.
std::string_view preset_text(std::string_view name);

/// The preset every command uses when given neither a preset nor a file.
inline constexpr std::string_view kDefaultPreset = "bantam";

}  // namespace sjacert
