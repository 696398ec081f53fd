// sjacert presets | show-config | init
#include <fmt/format.h>

#include "cli/common.hpp"
#include "model/scenario_io.hpp"
#include "model/scenario_template.hpp"
#include "model/settings.hpp"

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
  auto table = std::make_shared<bool>(false);
  add_scenario_options(*cmd, *options);
  cmd->add_flag("--settings-table", *table,
                "Print the table of every configuration key (type, default, range, unit, meaning) as Markdown");
  cmd->callback([options, table] {
    if (*table) {
      fmt::print("{}", settings_table_markdown());
      return;
    }
    fmt::print("{}", configuration_to_toml(load_configuration(*options)));
  });
}

void register_init(CLI::App& app) {
  auto* cmd = app.add_subcommand("init",
                                 "Print a new scenario for your aircraft: placeholders of the right shape, every key "
                                 "explained, the run settings' defaults");
  auto states = std::make_shared<int>(3);
  auto arrays = std::make_shared<int>(6);
  cmd->add_option("--states", *states, "Number of states n (the size of A)")->required();
  cmd->add_option("--arrays", *arrays, "Number of SJA arrays m (the columns of B), at least n")->required();
  name_option_flags(*cmd, {{"states", "--states"}, {"arrays", "--arrays"}});
  cmd->callback([states, arrays] {
    const Configuration c = scenario_template(*states, *arrays);
    const std::string text = configuration_to_toml(c);
    // The template must read back: a template the reader refused would be a defect, not bad input.
    parse_configuration(text, "sjacert init");
    fmt::print("{}", text);
  });
}

}  // namespace sjacert::cli
