// sjacert presets | show-config
#include <fmt/format.h>

#include "cli/common.hpp"
#include "model/scenario_io.hpp"

namespace sjacert::cli {

void register_presets(CLI::App& app) {
  auto* cmd = app.add_subcommand("presets", "List the scenarios compiled into the binary");
  cmd->callback([] {
    for (const PresetInfo& p : preset_list()) fmt::print("{:<12} {}\n", p.name, p.description);
  });
}

void register_show_config(CLI::App& app) {
  auto* cmd = app.add_subcommand("show-config",
                                 "Print the fully resolved configuration as TOML (a starting point for a file)");
  auto options = std::make_shared<ScenarioOptions>();
  add_scenario_options(*cmd, *options);
  cmd->callback([options] { fmt::print("{}", configuration_to_toml(load_configuration(*options))); });
}

}  // namespace sjacert::cli
