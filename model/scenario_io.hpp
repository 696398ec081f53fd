#pragma once
/// Reading configurations (a scenario and its run settings) from TOML — embedded presets and
/// files, layered in order — and writing them back.
///
/// Every problem throws InputError naming the source, the line where there is one, and the
/// TOML key, e.g. `my.toml:52: gains.k_s: expected 3 entries, got 2`.  Keys that are not part
/// of the schema are errors too (with a suggestion when one is close): a mistyped key never
/// falls back to a default silently.

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "model/configuration.hpp"
#include "model/presets.hpp"
#include "model/scenario.hpp"

namespace sjacert {

/// One TOML document of a layered configuration.
struct ConfigurationText {
  std::string text;
  std::string source;  ///< file name or "preset:NAME", used in messages
};

/// Parses and validates the layers in order: a key in a later document overrides the same
/// key of an earlier one (tables merge key by key).  At least one layer.
Configuration parse_configuration(const std::vector<ConfigurationText>& layers);
Configuration parse_configuration(std::string_view text, const std::string& source);

/// The text of a file as a layer; throws InputError for a directory or an unreadable file.
/// "-" reads standard input.
ConfigurationText read_configuration_file(const std::string& path);

/// A preset as a layer.
ConfigurationText preset_layer(std::string_view name);

/// The preset (when not empty) followed by the files, or the default preset alone when both
/// are empty.
Configuration load_configuration(std::string_view preset, const std::vector<std::string>& files);

/// An embedded preset.
Configuration load_preset_configuration(std::string_view name);
/// The scenario of an embedded preset (its run settings dropped).
Scenario load_preset(std::string_view name);
/// The scenario of one TOML file.
Scenario load_scenario_file(const std::string& path);
/// The scenario of one TOML text.
Scenario parse_scenario(std::string_view text, const std::string& source);

/// The first words of the line configuration_to_toml adds to the leading comment (a reader
/// drops it, so that writing twice gives the same text).
inline constexpr std::string_view kWriterHeader = "# Fully resolved configuration";

/// The fully resolved configuration as TOML: every default explicit, each number as the
/// shortest decimal that reads back to the same double, and the source comments of the input
/// kept above their keys.  parse_configuration of the result gives the same configuration.
std::string configuration_to_toml(const Configuration& configuration);
/// The value text configuration_to_toml writes for each key ("gains.k_s" -> "[0.1, 0.15, 2.3]"),
/// without comments; and the fingerprint of a text (the first 12 hex digits of its SHA-256).
std::map<std::string, std::string> written_values(const Configuration& configuration);
std::string value_fingerprint(std::string_view text);
/// The fingerprint of the model (plant and sja values) the description and notes were written for.
std::string model_fingerprint(const Configuration& configuration);
/// The comment line that carries a fingerprint: "# (note for the value 1a2b3c4d5e6f)" or
/// "# (notes for the model 1a2b3c4d5e6f)".
inline constexpr std::string_view kValueMarker = "# (note for the value ";
inline constexpr std::string_view kModelMarker = "# (notes for the model ";

/// The same for a scenario built in code, with default run settings.
std::string scenario_to_toml(const Scenario& scenario);

/// Re-validates a scenario built or modified in code (the checks of parse_configuration).
void validate_scenario(const Scenario& scenario);

}  // namespace sjacert
