// The flags that set configuration keys (cli/common.hpp: add_setting_option) against the
// configuration reader: at every end of each key's stated range, one step inside and outside it,
// and at random values, the flag accepts a value exactly when a file that sets the key does.
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "cli/common.hpp"
#include "model/settings.hpp"
#include "support/setting_layers.hpp"

using namespace sjacert;
using namespace sjacert::testing;

namespace {

/// Texts to try for a setting: its range's ends and their neighbours, the middle, and random
/// values around the range, as the command line would be given them.
std::vector<std::string> probes(const SettingDescription& s, std::mt19937_64& rng) {
  std::vector<std::string> out;
  const SettingRange& r = s.range;
  const bool integer = s.type == SettingType::Integer;
  const double lo = r.lo > -1e300 ? r.lo : -1e6, hi = r.hi < 1e300 ? r.hi : 1e6;
  if (integer) {
    auto add = [&](long double v) {
      if (v >= 9223372036854775807.0L) out.push_back(v > 9223372036854775807.0L ? "9223372036854775808" : "9223372036854775807");
      else out.push_back(fmt::format("{}", static_cast<long long>(v)));
    };
    for (long double v : {static_cast<long double>(lo) - 1, static_cast<long double>(lo), static_cast<long double>(lo) + 1})
      add(v);
    if (hi >= 9.2e18) {
      add(9223372036854775807.0L);
      add(9223372036854775808.0L);
      out.push_back("9223372036854775806");
    } else {
      for (long double v : {static_cast<long double>(hi) - 1, static_cast<long double>(hi), static_cast<long double>(hi) + 1})
        add(v);
    }
    std::uniform_real_distribution<double> decade(0.0, 19.0);
    for (int i = 0; i < 20; ++i) {
      const double v = std::floor(std::pow(10.0, decade(rng)));
      add((i % 2 == 0 ? 1 : -1) * static_cast<long double>(std::min(v, 9.2e18)));
    }
    return out;
  }
  for (double v : {lo, hi, std::nextafter(lo, -1e308), std::nextafter(lo, 1e308), std::nextafter(hi, -1e308),
                   std::nextafter(hi, 1e308), 0.5 * (lo + hi), -1.0, 0.0, 1.0}) {
    // The neighbours of 0 are subnormal: the command line refuses a subnormal literal for every
    // number (cli/numbers.hpp), a rule of reading numbers, not of the key's range.
    if (v != 0.0 && std::fabs(v) < std::numeric_limits<double>::min()) continue;
    out.push_back(fmt::format("{:.17g}", v));
  }
  std::uniform_real_distribution<double> around(lo - 0.5 * (hi - lo) - 1.0, hi + 0.5 * (hi - lo) + 1.0);
  for (int i = 0; i < 20; ++i) out.push_back(fmt::format("{:.17g}", around(rng)));
  return out;
}

/// The same number as a TOML literal of the setting's type.
std::string toml_literal(const SettingDescription& s, const std::string& text) {
  if (s.type == SettingType::Integer) return text;
  return text.find_first_of(".en") == std::string::npos ? text + ".0" : text;
}

}  // namespace

TEST_CASE("a flag that sets a configuration key accepts what a file accepts, and nothing else", "[cli][settings]") {
  CLI::App app{"sjacert"};
  cli::register_commands(app);
  const std::vector<cli::SettingFlag> flags = cli::setting_flags();
  // The command line's settings: montecarlo --cases and --seed, simulate --seed, falsify --seed,
  // region --directions, optimize --train-cases, --validate-cases, --validate-seed, --deviation.
  REQUIRE(flags.size() >= 9);
  std::mt19937_64 rng(20261224);
  std::set<std::pair<std::string, std::string>> seen;
  int compared = 0;
  for (const cli::SettingFlag& f : flags) {
    INFO(f.command << " " << f.flag << " (" << f.key << ")");
    CHECK(seen.insert({f.command, f.flag}).second);
    const SettingDescription* s = find_setting(f.key);
    REQUIRE(s != nullptr);
    CLI::App* command = app.get_subcommand(f.command);
    const CLI::Option* option = command->get_option(f.flag);
    CHECK(option->get_description().find(f.key) != std::string::npos);
    CLI::Validator* check =
        const_cast<CLI::Option*>(option)->get_validator(s->type == SettingType::Integer ? "INTEGER_RANGE" : "NUMBER_RANGE");
    REQUIRE(check != nullptr);
    for (const std::string& text : probes(*s, rng)) {
      // validate_seed = train_seed (1 by default) is a rule between two keys, left to the
      // library's validation (it names optimize.validate_seed), not a range.
      if (f.key == "optimize.validate_seed" && text == "1") continue;
      std::string given = text;
      const std::string cli_refusal = (*check)(given);
      const std::string file_refusal = parse_error(layer(f.key, toml_literal(*s, text)));
      INFO(text << ": flag: '" << cli_refusal << "', file: '" << file_refusal << "'");
      CHECK(cli_refusal.empty() == file_refusal.empty());
      if (!cli_refusal.empty()) CHECK(cli_refusal.find(f.key) != std::string::npos);
      ++compared;
    }
  }
  CHECK(compared > 200);
}

TEST_CASE("a library option refused is named by the flag that set it", "[cli][settings]") {
  CLI::App app{"sjacert"};
  cli::register_commands(app);
  int named = 0;
  for (const CLI::App* command : app.get_subcommands({})) {
    for (const cli::OptionFlag& f : cli::option_flags(command->get_name())) {
      INFO(command->get_name() << " " << f.flag << " <- " << f.option);
      // Every flag named is one of the command's own.
      CHECK(command->get_option_no_throw(f.flag) != nullptr);
      const InputError e = InputError::option(f.option, " = 7: must be something else");
      CHECK(cli::flag_message(*command, e) == f.flag + " = 7: must be something else");
      ++named;
    }
    // An error about a file, or about an option no flag of this command sets, is unchanged.
    const InputError file("scenario.toml:3: gains.gamma", "must be positive");
    CHECK(cli::flag_message(*command, file) == std::string(file.what()));
    const InputError other = InputError::option("no_such_option", " = 1: refused");
    CHECK(cli::flag_message(*command, other) == "no_such_option = 1: refused");
  }
  CHECK(named >= 20);
}
