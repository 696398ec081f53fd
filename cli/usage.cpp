#include "cli/usage.hpp"

#include <cstdio>
#include <limits>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "model/edit_distance.hpp"
#include "solvers/distributed.hpp"

namespace sjacert::cli {

namespace {

/// The name nearest to `word`, when it is close enough to be a plausible typo: at most a third
/// of the word's length in edits (at least 2), as for configuration keys.
std::optional<std::string> nearest(const std::vector<std::string>& names, std::string_view word) {
  std::optional<std::string> best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const std::string& n : names) {
    const std::size_t d = edit_distance(word, n);
    if (d < best_d) {
      best_d = d;
      best = n;
    }
  }
  if (best && best_d <= std::max<std::size_t>(2, word.size() / 3)) return best;
  return std::nullopt;
}

std::vector<std::string> command_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) names.push_back(sub->get_name());
  return names;
}

void print(std::FILE* stream, const std::string& text) {
  if (process_rank() == 0) std::fputs(text.c_str(), stream);
}

std::string command_list(const CLI::App& app) {
  std::string list;
  for (const std::string& n : command_names(app)) list += (list.empty() ? "" : ", ") + n;
  return "the commands are " + list + " ('sjacert help' describes them)";
}

/// "'certfy' is not a command (did you mean 'certify'?); the commands are ...".
std::string unknown_command(const CLI::App& app, const std::string& word) {
  const auto near = nearest(command_names(app), word);
  return fmt::format("'{}' is not a command{}; {}", word, near ? fmt::format(" (did you mean '{}'?)", *near) : std::string(),
                     command_list(app));
}

}  // namespace

std::optional<int> handle_command_word(const CLI::App& app, int argc, const char* const* argv) {
  constexpr int kBadInput = 2;
  if (argc < 2) {
    print(stderr, "sjacert: a command is required; " + command_list(app) + "\n");
    return kBadInput;
  }
  const std::string word = argv[1];
  if (word == "help") {
    if (argc == 2) {
      print(stdout, app.help());
      return 0;
    }
    const std::string command = argv[2];
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      if (sub->get_name() == command && argc == 3) {
        print(stdout, sub->help());
        return 0;
      }
    if (argc > 3) {
      print(stderr, "sjacert: help takes at most one command ('sjacert help COMMAND')\n");
      return kBadInput;
    }
    print(stderr, "sjacert: " + unknown_command(app, command) + "\n");
    return kBadInput;
  }
  if (word.empty() || word[0] == '-') return std::nullopt;  // --help, --version, or an option CLI11 names
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    if (sub->get_name() == word) return std::nullopt;
  print(stderr, "sjacert: " + unknown_command(app, word) + "\n");
  return kBadInput;
}

std::string parse_error_message(CLI::App& app, const CLI::ParseError& error) {
  const std::string what = error.what();
  if (dynamic_cast<const CLI::RequiredError*>(&error) && app.get_subcommands().empty())
    return "a command is required; " + command_list(app);
  if (!dynamic_cast<const CLI::ExtrasError*>(&error)) return what;
  // CLI11 may hand an argument the command does not know back to the program (its list, not
  // the command's): look in both, and suggest among the options of the command given.
  const std::vector<CLI::App*> given = app.get_subcommands();
  CLI::App* command = given.empty() ? &app : given.front();
  for (const std::string& arg : app.remaining(true)) {
    if (arg.size() < 2 || arg[0] != '-') continue;
    const std::string name = arg.substr(0, arg.find('='));
    std::vector<std::string> options;
    for (const CLI::Option* opt : command->get_options()) {
      for (const std::string& l : opt->get_lnames()) options.push_back("--" + l);
      for (const std::string& s : opt->get_snames()) options.push_back("-" + s);
    }
    const auto near = nearest(options, name);
    const std::string label = command == &app ? "sjacert" : command->get_name();
    return fmt::format("{}: unknown option '{}'{}; 'sjacert help{}' lists the options", label, name,
                       near ? fmt::format(" (did you mean '{}'?)", *near) : std::string(),
                       command == &app ? std::string() : " " + command->get_name());
  }
  return what;
}

namespace {

struct CommandHelp {
  const char* command;
  const char* success;   ///< what exit 0 means
  const char* negative;  ///< what exit 1 means ("" when the command has no negative verdict)
  const char* examples[2];
};

// clang-format off
constexpr CommandHelp kCommandHelp[] = {
  {"presets", "listed", "", {"sjacert presets", "sjacert presets > presets.txt"}},
  {"show-config", "printed", "", {"sjacert show-config --preset bantam > mine.toml",
                                  "sjacert show-config --settings-table"}},
  {"init", "printed", "", {"sjacert init --states 3 --arrays 4 > mine.toml",
                           "sjacert init --states 1 --arrays 2 | sjacert simulate --config - --json > simulation.json"}},
  {"simulate", "simulated", "", {"sjacert simulate --json > simulation.json",
                                 "sjacert simulate --case 3 --seed 7 --out sim"}},
  {"montecarlo", "the study ran", "with --fail-on-diverge, a case that diverged or missed the criterion; with --target-pfail, the bound not demonstrated",
   {"sjacert montecarlo --cases 50 --seed 2",
    "sjacert montecarlo --cases 20 --shard 0/2 --shard-file s1.json && sjacert montecarlo --cases 20 --shard 1/2 --shard-file s2.json && sjacert merge s1.json s2.json"}},
  {"merge", "merged", "with --fail-on-diverge, a case that diverged or missed the criterion",
   {"sjacert montecarlo --cases 10 --shard 0/1 --shard-file s.json && sjacert merge s.json",
    "sjacert montecarlo --cases 10 --shard 0/1 --shard-file s.json && sjacert merge s.json --json > study.json"}},
  {"analyze", "CERTIFIED at the point", "NOT CERTIFIED at the point (a condition fails)",
   {"sjacert analyze", "sjacert analyze --preset bantam-b33 --json > point.json"}},
  {"certify", "CERTIFIED over the whole box", "NOT CERTIFIED or UNDECIDED over the box",
   {"sjacert certify", "sjacert certify --deviation 0.1 --json > box.json"}},
  {"envelope", "every level certified", "a level of the sweep is not certified",
   {"sjacert envelope --steps 4 --samples 200", "sjacert envelope --steps 3 --samples 100 --simulate --cases 2"}},
  {"design", "a design was found", "no ordering or allocation certifies the box",
   {"sjacert design --orderings --no-validate", "sjacert design --allocation --evaluations 30 --cases 2"}},
  {"identify", "identified", "a parameter not identifiable, or residuals that reject the model",
   {"sjacert bench-data --out bench.csv && sjacert identify --bench bench.csv",
    "sjacert bench-data --out bench.csv && sjacert identify --bench bench.csv --box-out box.toml"}},
  {"bench-data", "written", "", {"sjacert bench-data --out bench.csv", "sjacert bench-data --noise 0.05 --points 50 --out bench.csv"}},
  {"region", "a certified set at some scale", "no certified set at any scale",
   {"sjacert region --ks-scale 1:1:1 --directions 2", "sjacert region --ks-scale 1:1e3:3 --no-basin --json > region.json"}},
  {"optimize", "better gains that keep the start's certificate", "infeasible, worse than the start on validation, or a certificate condition lost",
   {"sjacert optimize --budget 6 --train-cases 4 --validate-cases 8",
    "sjacert optimize --budget 6 --train-cases 4 --validate-cases 8 --out opt && sjacert analyze --preset bantam --config opt/gains.toml"}},
  {"falsify", "the worst case found converges", "the search found a case that does not converge (or diverges)",
   {"sjacert falsify --budget 20", "sjacert falsify --measure peak_u --budget 20 --json > worst.json"}},
  {"margins", "the linear part is stable at every point", "the linear part is unstable at theta_hat or a corner",
   {"sjacert margins", "sjacert margins --frequencies 500 --json > margins.json"}},
  {"robustness", "every case converges with the configured sample period and delay", "a case fails with the configured sample period or delay",
   {"sjacert robustness --cases 4 --bisections 4", "sjacert robustness --cases 4 --bisections 4 --json > robustness.json"}},
  {"review", "CERTIFIED", "NOT CERTIFIED, or a condition fails",
   {"sjacert review --quick --out review", "sjacert review --quick --out review; sjacert review --verify review/certificate.json"}},
};
// clang-format on

const CommandHelp* help_of(const std::string& command) {
  for (const CommandHelp& h : kCommandHelp)
    if (command == h.command) return &h;
  return nullptr;
}

}  // namespace

std::vector<std::string> help_examples(const std::string& command) {
  const CommandHelp* h = help_of(command);
  if (!h) return {};
  return {h->examples[0], h->examples[1]};
}

void add_help_footers(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    const CommandHelp* h = help_of(sub->get_name());
    if (!h) continue;
    std::string footer = fmt::format("\nExamples:\n  {}\n  {}\n\nExit codes:\n  0  {}\n", h->examples[0], h->examples[1],
                                     h->success);
    if (*h->negative) footer += fmt::format("  1  {}\n", h->negative);
    footer +=
        "  2  bad input or usage (one line naming the file and key, or the option; nothing written)\n"
        "  3  the output cannot be written\n"
        "  4  internal error\n"
        "  130/143  interrupted (SIGINT/SIGTERM); no output left";
    sub->footer(footer);
  }
}

}  // namespace sjacert::cli
