#include "model/presets.hpp"

#include "model/input_error.hpp"
#include "model/scenario_io.hpp"

namespace sjacert {

namespace detail {
extern const std::pair<std::string_view, std::string_view> kPresets[];
extern const std::size_t kPresetCount;
}  // namespace detail

std::vector<PresetInfo> preset_list() {
  std::vector<PresetInfo> out;
  for (std::size_t i = 0; i < detail::kPresetCount; ++i) {
    const std::string name(detail::kPresets[i].first);
    out.push_back({name, parse_scenario(detail::kPresets[i].second, "preset:" + name).description});
  }
  return out;
}

std::string_view preset_text(std::string_view name) {
  std::string known;
  for (std::size_t i = 0; i < detail::kPresetCount; ++i) {
    if (detail::kPresets[i].first == name) return detail::kPresets[i].second;
    known += (i ? ", " : "") + std::string(detail::kPresets[i].first);
  }
  throw InputError("preset", "unknown preset '" + std::string(name) + "' (known: " + known + ")");
}

}  // namespace sjacert
