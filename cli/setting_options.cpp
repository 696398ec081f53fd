// Flags that set configuration keys, checked and described from model/settings (cli/common.hpp:
// add_setting_option, setting_check, setting_flags), and the whole command line (register_commands).
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>

#include <fmt/format.h>

#include "cli/common.hpp"
#include "cli/numbers.hpp"
#include "cli/usage.hpp"
#include "model/settings.hpp"

namespace sjacert::cli {

namespace {

const SettingDescription& described(std::string_view key) {
  const SettingDescription* s = find_setting(key);
  if (!s || (s->type != SettingType::Integer && s->type != SettingType::Number))
    throw std::logic_error(fmt::format("{} is not a described integer or number setting", key));
  return *s;
}

std::string integer_text(std::int64_t v) {
  return v == std::numeric_limits<std::int64_t>::max() ? "2^63-1" : std::to_string(v);
}

std::mutex registry_mutex;
std::vector<SettingFlag>& registry() {
  static std::vector<SettingFlag> flags;
  return flags;
}

}  // namespace

CLI::Validator setting_check(std::string_view key) {
  const SettingDescription& s = described(key);
  const SettingRange r = s.range;
  const std::string name(s.key);
  if (s.type == SettingType::Integer) {
    const auto [lo, hi] = r.integer_bounds();
    const std::string range = fmt::format("[{}, {}]", integer_text(lo), integer_text(hi));
    const CLI::Validator base = integer_in(lo, hi, range);
    return CLI::Validator(
        [base, name](std::string& text) -> std::string {
          const std::string why = base(text);
          return why.empty() ? why : fmt::format("{} ({})", why, name);
        },
        range, "INTEGER_RANGE");
  }
  const std::string range = r.text();
  const std::string verb = r.lo > -std::numeric_limits<double>::infinity() && r.hi < std::numeric_limits<double>::infinity()
                               ? "lie in"
                               : "be";
  return CLI::Validator(
      [r, name, range, verb](std::string& text) -> std::string {
        std::string why;
        const auto v = parse_number(text, &why);
        if (!v) return why;
        const bool above = r.lo_open ? *v > r.lo : *v >= r.lo, below = r.hi_open ? *v < r.hi : *v <= r.hi;
        if (above && below) return std::string();
        return fmt::format("{} must {} {} ({})", text, verb, range, name);
      },
      range.empty() ? "finite" : range, "NUMBER_RANGE");
}

CLI::Option* setting_option(CLI::Option* option, const CLI::App& command, std::string_view key, const std::string& what) {
  const SettingDescription& s = described(key);
  std::string range = s.type == SettingType::Integer ? setting_check(key).get_description() : s.range.text();
  option->check(setting_check(key));
  option->description(fmt::format("{} (default: {} = {}; range {})", what, s.key, s.default_value,
                                  range.empty() ? "any finite number" : range));
  const std::lock_guard lock(registry_mutex);
  registry().push_back({command.get_name(), option->get_name(), std::string(s.key)});
  return option;
}

std::vector<SettingFlag> setting_flags() {
  const std::lock_guard lock(registry_mutex);
  return registry();
}

namespace {
std::map<std::string, std::vector<OptionFlag>>& option_registry() {
  static std::map<std::string, std::vector<OptionFlag>> flags;
  return flags;
}
}  // namespace

void name_option_flags(const CLI::App& command, std::vector<OptionFlag> flags) {
  const std::lock_guard lock(registry_mutex);
  option_registry()[command.get_name()] = std::move(flags);
}

std::vector<OptionFlag> option_flags(const std::string& command) {
  const std::lock_guard lock(registry_mutex);
  const auto it = option_registry().find(command);
  return it == option_registry().end() ? std::vector<OptionFlag>{} : it->second;
}

std::string flag_message(const CLI::App& command, const InputError& e) {
  if (!e.option_name().empty())
    for (const OptionFlag& f : option_flags(command.get_name()))
      if (f.option == e.option_name()) return f.flag + e.option_rest();
  return e.what();
}

void register_commands(CLI::App& app) {
  register_presets(app);
  register_show_config(app);
  register_init(app);
  register_simulate(app);
  register_montecarlo(app);
  register_merge(app);
  register_analyze(app);
  register_certify(app);
  register_envelope(app);
  register_design(app);
  register_identify(app);
  register_bench_data(app);
  register_region(app);
  register_optimize(app);
  register_falsify(app);
  register_margins(app);
  register_robustness(app);
  register_review(app);
  exact_numbers(app);
  add_help_footers(app);
}

}  // namespace sjacert::cli
