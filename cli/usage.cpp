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

}  // namespace sjacert::cli
