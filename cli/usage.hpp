#pragma once
/// Usage conventions of the command line that CLI11 does not provide: the command list for
/// `sjacert` alone and `sjacert help [COMMAND]`, and "did you mean" for a mistyped command or
/// option.

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace sjacert::cli {

/// Handles the first word before CLI11 parses: no word at all (one line on stderr with the
/// command names, exit 2: a usage error), `help` (the commands and what each does on stdout,
/// exit 0), `help COMMAND` (that command's --help, exit 0) and a word that is no command (one
/// line naming the nearest command and the list, exit 2).  nullopt: parse normally.  Under MPI
/// only rank 0 prints.
std::optional<int> handle_command_word(const CLI::App& app, int argc, const char* const* argv);

/// Ends every command's --help with two examples and the exit-code table (what 0 and 1 mean
/// for that command).  The examples run as written from an empty directory (a test runs each).
void add_help_footers(CLI::App& app);

/// The examples of `command` (two shell lines each), as the --help footer shows them.
std::vector<std::string> help_examples(const std::string& command);

/// The message of a parse error, with "(did you mean '--threads'?)" after an unknown option of
/// the command that was given, when one of its options is close.
std::string parse_error_message(CLI::App& app, const CLI::ParseError& error);

}  // namespace sjacert::cli
