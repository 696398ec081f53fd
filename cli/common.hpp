#pragma once
/// What the commands share: the scenario options, validators, the one place that writes
/// output directories, progress lines and the exit-code table.
///
/// Exit codes (every command):
///   0  success, or certified
///   1  a negative verdict (not certified; with --fail-on-diverge a diverged or unconverged case)
///   2  bad input or usage (one line on stderr naming the file and key, or the option)
///   3  cannot write output (the operating system's reason is printed)
///   4  internal error
///   130 / 143  interrupted by SIGINT / SIGTERM (no partial output is left)

#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string_view>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "model/configuration.hpp"
#include "model/input_error.hpp"
#include "model/run_settings.hpp"
#include "model/scenario.hpp"
#include "cli/numbers.hpp"
#include "cli/work.hpp"

namespace sjacert::cli {

enum ExitCode : int { kSuccess = 0, kNegativeVerdict = 1, kBadInput = 2, kCannotWrite = 3, kInternalError = 4 };

/// --preset NAME and --config FILE... (repeatable; later files override keys of earlier ones;
/// "-" reads standard input).  With neither, the default preset.
struct ScenarioOptions {
  std::string preset;
  std::vector<std::string> configs;
};
void add_scenario_options(CLI::App& command, ScenarioOptions& options);
/// --threads bound to `threads` (0 = every core; no result depends on it), at most kMaxThreads.
inline constexpr int kMaxThreads = 4096;
void add_threads_option(CLI::App& command, int& threads);
/// Loads the configuration; its warnings (keys that change nothing) go to stderr.
Configuration load_configuration(const ScenarioOptions& options);
/// The options as a command repeats them: " --preset P --config F..." (shell-quoted where
/// needed; "" with neither), so that a printed replay command loads the same configuration.
std::string scenario_arguments(const ScenarioOptions& options);

/// Finite numbers only (CLI11's ranges let NaN through).
extern const CLI::Validator kFinite;
/// A number below / above `limit`, else `why` (for bounds CLI::Range cannot state: open ones).
CLI::Validator number_below(double limit, std::string why);
CLI::Validator number_above(double limit, std::string why);

/// A flag that sets one configuration key (model/settings.hpp) for one run.  Its check is the
/// key's type and range as the description states them, so that the flag and the file accept
/// the same values, and its help is `what` followed by the key, its default and its range.
/// `command` is the command's name (the registry below names it).
/// The option's help is set here, so `add_option` gets none.
CLI::Option* setting_option(CLI::Option* option, const CLI::App& command, std::string_view key, const std::string& what);
template <class T>
CLI::Option* add_setting_option(CLI::App& command, const std::string& flag, std::string_view key, T& target,
                                const std::string& what) {
  return setting_option(command.add_option(flag, target), command, key, what);
}
/// The check of a setting's flag: an integer or a number in the key's range (named
/// "INTEGER_RANGE" or "NUMBER_RANGE").  Throws std::logic_error for a key that is not described.
CLI::Validator setting_check(std::string_view key);
/// Every flag registered by add_setting_option: (command, flag, key).
struct SettingFlag {
  std::string command, flag, key;
};
std::vector<SettingFlag> setting_flags();

/// The flags that set library options of a command: {"beta_margin", "--beta-margin"}.  The
/// library names an option it refuses by its own name (InputError::option_name); for these, the
/// command's message names the flag the user typed instead (flag_message).
struct OptionFlag {
  std::string option, flag;
};
void name_option_flags(const CLI::App& command, std::vector<OptionFlag> flags);
/// The message of `e` for a run of `command`: with its option's flag when that flag set it.
std::string flag_message(const CLI::App& command, const InputError& e);
/// The flags of name_option_flags(command).
std::vector<OptionFlag> option_flags(const std::string& command);

/// Registers every command (cli/cmd_*.cpp), the exact-number checks and the help footers: the
/// program's whole command line.
void register_commands(CLI::App& app);

/// --out DIR [--force]: where a command writes its files, all or nothing.  --force replaces an
/// existing non-empty --out whole (and nothing else: see --allow-unstable-step).
struct OutputOptions {
  std::string directory;
  bool force = false;
  bool requested() const { return !directory.empty(); }
};
void add_output_options(CLI::App& command, OutputOptions& options, const std::string& what);
/// Rejects an unusable target before any work is done: an existing non-empty directory
/// without --force (exit 2), a path that is a file.
void check_output_target(const OutputOptions& options);

/// --allow-unstable-step bound to `allow`.
void add_unstable_step_option(CLI::App& command, bool& allow);

/// Before a fixed-step run: refuses (exit 2) a step outside RK4's stability region for the
/// closed loop's linear part over the scenario's box (analysis/simulation/step_stability.hpp); with
/// --allow-unstable-step it warns on stderr and the run goes ahead, and every run whose step is
/// outside the region at its own parameters reports step_stability "unstable" and does not
/// count as converged.
void check_step(const Scenario& scenario, const SimulationSettings& settings, bool allow_unstable_step);

/// SIGINT and SIGTERM for the whole run (call it first in main, before any thread starts):
/// they are blocked in every thread and taken by one thread.  An output's write and its rename
/// into place are one step for it (it waits for them to finish).  Before an output is in place,
/// a signal removes the temporary output and ends the process with 130 / 143; once it is in
/// place the command has done its work, and it ends with its own exit code (after its summary),
/// or, if it has not ended 10 s later, its outputs are removed and it ends with 130 / 143.  So
/// the outcome is one of two: the command's own exit code with its complete output, or 130 /
/// 143 and nothing left.  A signal is never ignored, not even one the parent process ignores
/// (as a shell does for background jobs).
void handle_interrupts();

/// Files to write into an output directory: (relative path, content).
using OutputFiles = std::vector<std::pair<std::string, std::string>>;
/// Writes every file into one temporary directory beside the target and renames that
/// directory into place once; with --force an existing target is replaced whole.  On failure
/// nothing is left behind and OutputError is thrown; SIGINT/SIGTERM (handle_interrupts) leave
/// either nothing (exit 130/143) or the complete output (the command's own exit code).
/// Under MPI only rank 0 writes (the others return).
void write_outputs(const OutputOptions& options, const OutputFiles& files);

/// An output directory written file by file while a command runs (a study too large to hold
/// its files in memory): into a temporary directory beside the target, renamed into place by
/// commit() as write_outputs does.  Destroyed without commit() (an error, an exception), it
/// leaves nothing; a signal between two writes removes it (handle_interrupts).  Failures throw
/// OutputError (exit 3).  Under MPI only rank 0 writes (on the others every call does nothing).
class StagedOutput {
 public:
  explicit StagedOutput(const OutputOptions& options);
  ~StagedOutput();
  StagedOutput(const StagedOutput&) = delete;
  StagedOutput& operator=(const StagedOutput&) = delete;
  /// One whole file (relative path).
  void write(const std::string& name, std::string_view content);
  /// More of a file that stays open until commit() (created by the first call).
  void append(const std::string& name, std::string_view content);
  void commit();

 private:
  struct Files;
  [[noreturn]] void fail(const std::string& what);
  void stop_if_interrupted() const;
  std::ofstream& stream(const std::string& name, bool append);
  /// One whole file (closed at once) or more of a file that stays open.
  void put(const std::string& name, std::string_view content, bool whole);
  std::string directory_;
  std::filesystem::path target_, temporary_;
  std::unique_ptr<Files> files_;
  bool committed_ = false;
};

/// One file (`option` names it in messages), written to a temporary sibling and renamed into
/// place; an existing file is refused (exit 2) unless `force`.  Under MPI only rank 0 writes.
void check_output_file(const std::string& option, const std::string& path, bool force);
void write_output_file(const std::string& option, const std::string& path, const std::string& content, bool force);

/// A JSON document as printed or written: `j` with the version and commit of the program that
/// produced it ("sjacert": {"version", "commit"}), indented.
std::string json_text(nlohmann::json j);
/// json_text(j) with j[key] the array of `count` entries made by entry(0), entry(1), ...: the
/// same text, handed to `out` piece by piece, so that the array is never in memory whole.
/// `j` must be an object without `key`.
void write_json_text(nlohmann::json j, const std::string& key, std::int64_t count,
                     const std::function<nlohmann::json(std::int64_t)>& entry,
                     const std::function<void(std::string_view)>& out);

/// The output could not be written (exit 3).
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Thrown by a command, after it has printed its output, to end the program with a nonzero
/// exit code that is a result rather than an error (e.g. `certify`: 1 = not certified).
struct CommandExit {
  int code = kNegativeVerdict;
};

/// Whether a progress line is shown.
enum class ProgressDisplay { Terminal, Off };

/// A progress line on stderr ("label 7/20  35 %  ~3 s left"), shown only on a terminal.
class Progress {
 public:
  Progress(std::string label, ProgressDisplay display);
  void operator()(std::int64_t done, std::int64_t total);

 private:
  std::string label_;
  bool enabled_;
  double start_;
};
/// Terminal unless JSON goes to stdout.
ProgressDisplay progress_display(bool json);

/// Each command registers itself; the functions live in cli/cmd_*.cpp.
void register_presets(CLI::App& app);
void register_show_config(CLI::App& app);
void register_init(CLI::App& app);
void register_simulate(CLI::App& app);
void register_montecarlo(CLI::App& app);
void register_merge(CLI::App& app);
void register_analyze(CLI::App& app);
void register_certify(CLI::App& app);
void register_envelope(CLI::App& app);
void register_design(CLI::App& app);
void register_identify(CLI::App& app);
void register_bench_data(CLI::App& app);
void register_region(CLI::App& app);
void register_falsify(CLI::App& app);
void register_margins(CLI::App& app);
void register_robustness(CLI::App& app);
void register_optimize(CLI::App& app);
void register_review(CLI::App& app);

}  // namespace sjacert::cli
