#pragma once
/// Options shared by the commands and the one place that writes outputs.

#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "model/scenario.hpp"

namespace sjacert::cli {

/// --preset NAME | --config FILE (default: the bantam preset).
struct ScenarioOptions {
  std::string preset;
  std::string config;
};
void add_scenario_options(CLI::App& command, ScenarioOptions& options);
Scenario load_scenario(const ScenarioOptions& options);

/// Files to write into an output directory, all or none: every file is written to a
/// temporary name first and renamed only when all were written.
using OutputFiles = std::vector<std::pair<std::string, std::string>>;  // (file name, content)
void write_outputs(const std::string& directory, const OutputFiles& files);

/// Parses "a,b,c" into numbers; throws InputError naming `option`.
std::vector<double> parse_list(const std::string& text, const std::string& option);

/// A progress line on stderr ("label 7/20  35 %  ~3 s left"), silent when stderr is not a
/// terminal or in JSON mode.
class Progress {
 public:
  Progress(std::string label, bool enabled);
  void operator()(int done, int total);
 private:
  std::string label_;
  bool enabled_;
  double start_;
};

/// Thrown by a command, after it has printed its output, to end the program with a nonzero
/// exit code that is a result rather than an error (e.g. `certify`: 1 = not certified).
/// main() returns `code` and prints nothing.
struct CommandExit {
  int code = 1;
};

/// Each command registers itself; the functions live in cli/cmd_*.cpp.
void register_presets(CLI::App& app);
void register_show_config(CLI::App& app);
void register_simulate(CLI::App& app);
void register_montecarlo(CLI::App& app);
void register_analyze(CLI::App& app);

void register_certify(CLI::App& app);
void register_envelope(CLI::App& app);
void register_design(CLI::App& app);
void register_identify(CLI::App& app);
void register_bench_data(CLI::App& app);

}  // namespace sjacert::cli
