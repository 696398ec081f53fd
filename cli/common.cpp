#include "cli/common.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "model/input_error.hpp"
#include "model/scenario_io.hpp"

namespace sjacert::cli {

void add_scenario_options(CLI::App& command, ScenarioOptions& options) {
  auto* preset = command.add_option("--preset", options.preset,
                                    "Embedded scenario (see 'sjacert presets'); default bantam");
  auto* config = command.add_option("--config", options.config, "Scenario TOML file");
  preset->excludes(config);
}

Scenario load_scenario(const ScenarioOptions& options) {
  if (!options.config.empty()) return load_scenario_file(options.config);
  return load_preset(options.preset.empty() ? "bantam" : options.preset);
}

void write_outputs(const std::string& directory, const OutputFiles& files) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(directory, ec);
  if (ec) throw InputError("--out " + directory, "cannot create directory: " + ec.message());
  std::vector<std::pair<fs::path, fs::path>> staged;
  auto cleanup = [&] {
    for (const auto& [tmp, final_path] : staged) fs::remove(tmp, ec);
  };
  for (const auto& [name, content] : files) {
    const fs::path final_path = fs::path(directory) / name;
    const fs::path tmp = fs::path(directory) / ("." + name + ".partial");
    std::ofstream out(tmp, std::ios::binary);
    out << content;
    out.close();
    staged.emplace_back(tmp, final_path);
    if (!out) {
      cleanup();
      throw InputError("--out " + directory, "cannot write " + name);
    }
  }
  for (const auto& [tmp, final_path] : staged) fs::rename(tmp, final_path);
}

std::vector<double> parse_list(const std::string& text, const std::string& option) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      const double v = std::stod(item, &used);
      if (used != item.size() || !std::isfinite(v)) throw std::invalid_argument(item);
      values.push_back(v);
    } catch (const std::exception&) {
      throw InputError(option, "'" + item + "' is not a finite number");
    }
  }
  if (values.empty()) throw InputError(option, "expected a comma-separated list of numbers");
  return values;
}

namespace {
double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

Progress::Progress(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled && isatty(STDERR_FILENO)), start_(now_seconds()) {}

void Progress::operator()(int done, int total) {
  if (!enabled_) return;
  const double elapsed = now_seconds() - start_;
  const double left = done > 0 ? elapsed * (total - done) / done : 0.0;
  std::fprintf(stderr, "\r%s %d/%d  %3.0f %%  ~%.0f s left   ", label_.c_str(), done, total,
               100.0 * done / total, left);
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

}  // namespace sjacert::cli
