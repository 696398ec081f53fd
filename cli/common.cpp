#include "cli/common.hpp"
#include "reports/version.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <pthread.h>
#include <random>
#include <system_error>
#include <thread>

#include <fmt/format.h>

#include "analysis/simulation/step_stability.hpp"
#include "model/input_error.hpp"
#include "solvers/distributed.hpp"
#include "model/scenario_io.hpp"

namespace sjacert::cli {

namespace fs = std::filesystem;

void add_scenario_options(CLI::App& command, ScenarioOptions& options) {
  command.add_option("--preset", options.preset,
                     fmt::format("Embedded scenario (see 'sjacert presets'); default {} when no --config is given",
                                 kDefaultPreset));
  command.add_option("--config", options.configs,
                     "Configuration TOML file; repeat to layer files (later keys override earlier ones; "
                     "with --preset the files go on top of it); '-' reads standard input")
      ->take_all();
}

Configuration load_configuration(const ScenarioOptions& options) {
  Configuration c = sjacert::load_configuration(options.preset, options.configs);
  if (process_rank() == 0)
    for (const std::string& w : c.warnings) std::fprintf(stderr, "sjacert: warning: %s\n", w.c_str());
  return c;
}

namespace {
/// A word as a POSIX shell reads it back: as is when it holds only safe characters, else in
/// single quotes.
std::string shell_word(const std::string& w) {
  const bool safe = !w.empty() && w.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                                                      "_-+=./:,@%") == std::string::npos;
  if (safe) return w;
  std::string out = "'";
  for (char c : w) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
}  // namespace

std::string scenario_arguments(const ScenarioOptions& options) {
  std::string out;
  if (!options.preset.empty()) out += " --preset " + shell_word(options.preset);
  for (const std::string& f : options.configs) out += " --config " + shell_word(f);
  return out;
}

const CLI::Validator kFinite(
    [](std::string& text) -> std::string {
      double v = 0.0;
      if (!CLI::detail::lexical_cast(text, v)) return "'" + text + "' is not a number";
      return std::isfinite(v) ? std::string() : "'" + text + "' is not a finite number";
    },
    "FINITE");

CLI::Validator number_below(double limit, std::string why) {
  return CLI::Validator(
      [limit, why](std::string& text) {
        std::string bad;
        const auto v = parse_number(text, &bad);
        return !v ? bad : *v < limit ? std::string() : why;
      },
      "");
}

CLI::Validator number_above(double limit, std::string why) {
  return CLI::Validator(
      [limit, why](std::string& text) {
        std::string bad;
        const auto v = parse_number(text, &bad);
        return !v ? bad : *v > limit ? std::string() : why;
      },
      "");
}

void add_output_options(CLI::App& command, OutputOptions& options, const std::string& what) {
  command.add_option("--out", options.directory, "Directory for " + what + " (written all or nothing)")
      ->check([](const std::string& d) { return d.empty() ? "an empty directory name" : std::string(); });
  command.add_flag("--force", options.force, "Replace an existing non-empty --out directory");
}

void add_unstable_step_option(CLI::App& command, bool& allow) {
  command.add_flag("--allow-unstable-step", allow,
                   "Run even with an RK4 step outside the stability region of the loop (such runs never count as "
                   "converged)");
}

void check_step(const Scenario& scenario, const SimulationSettings& settings, bool allow_unstable_step) {
  const StepStabilityResult r = check_rk4_step(scenario, settings);
  if (r.status != StepStability::Unstable) return;
  if (!allow_unstable_step)
    throw InputError(scenario.source + ": simulation.step", r.message + " (or --allow-unstable-step to run anyway)");
  if (process_rank() == 0)
    std::fprintf(stderr, "sjacert: warning: %s; running anyway (--allow-unstable-step): a run whose step is outside "
               "the region at its parameters reports step_stability 'unstable' and never counts as converged\n",
                 r.message.c_str());
}

void check_output_target(const OutputOptions& o) {
  if (!o.requested()) return;
  std::error_code ec;
  const fs::path target(o.directory);
  if (fs::exists(target, ec) && !fs::is_directory(target, ec))
    throw InputError("--out " + o.directory, "exists and is not a directory");
  if (!o.force && fs::is_directory(target, ec) && !fs::is_empty(target, ec))
    throw InputError("--out " + o.directory, "is a non-empty directory; use --force to replace it");
}

namespace {

// SIGINT and SIGTERM are blocked in every thread and taken by one thread (handle_interrupts),
// which records the signal and then takes the mutex.  An output is written and renamed into
// place with the mutex held; the writer looks at the recorded signal before each file and before
// the rename, and on a signal removes its temporary tree and ends the process.  So the signal
// thread never acts in the middle of a write: when it gets the mutex, either no output is in
// place (it ends the process at once), or one is, and the command has done its work and has only
// its summary to print: it is left to end with its own exit code, unless it has not ended after
// kInterruptGrace, when its outputs are removed and the process ends with 130 / 143 after all.
// The state is never destroyed: the signal thread may run while the process exits.
struct InterruptState {
  std::mutex mutex;
  std::atomic<int> signal{0};       ///< the signal received, 0 before any
  std::vector<fs::path> writing;    ///< temporary trees being written
  std::vector<fs::path> committed;  ///< outputs renamed into place
};
InterruptState& interrupt_state() {
  static InterruptState* state = new InterruptState;
  return *state;
}

/// How long a command whose output is in place may take to end on its own after a signal.
constexpr std::chrono::seconds kInterruptGrace{10};

/// Removes every output, written or being written, and ends the process (with the mutex held,
/// so that nothing is committed meanwhile).
[[noreturn]] void end_interrupted(const InterruptState& state, int signal_number) {
  for (const auto* list : {&state.writing, &state.committed})
    for (const fs::path& p : *list) {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  ::_exit(128 + signal_number);
}

[[noreturn]] void on_interrupt(int signal_number) {
  InterruptState& state = interrupt_state();
  state.signal.store(signal_number);
  std::unique_lock<std::mutex> lock(state.mutex);
  if (!state.committed.empty()) {
    lock.unlock();
    std::this_thread::sleep_for(kInterruptGrace);
    lock.lock();
  }
  end_interrupted(state, signal_number);
}

void interrupt_thread(sigset_t signals) {
  int signal_number = 0;
  while (sigwait(&signals, &signal_number) != 0) {
  }
  on_interrupt(signal_number);
}

/// Where one output is being written: holds the interrupt mutex from construction until
/// destruction (the whole write and its rename), with the temporary path on the list of what an
/// interrupt removes; commit(target) records the output renamed into place instead.
class OutputTransaction {
 public:
  explicit OutputTransaction(fs::path temporary) : lock_(interrupt_state().mutex), path_(std::move(temporary)) {
    interrupt_state().writing.push_back(path_);
  }
  /// Called before each file and before the rename: after a signal, the temporary tree (and
  /// any output committed before) goes and the process ends.
  void stop_if_interrupted() const {
    if (const int signal_number = interrupt_state().signal.load()) end_interrupted(interrupt_state(), signal_number);
  }
  void commit(const fs::path& target) {
    std::erase(interrupt_state().writing, path_);
    interrupt_state().committed.push_back(target);
    committed_ = true;
  }
  ~OutputTransaction() {
    if (!committed_) std::erase(interrupt_state().writing, path_);
  }
  OutputTransaction(const OutputTransaction&) = delete;
  OutputTransaction& operator=(const OutputTransaction&) = delete;

 private:
  std::unique_lock<std::mutex> lock_;
  fs::path path_;
  bool committed_ = false;
};

fs::path temporary_sibling(const fs::path& target) {
  std::random_device rd;
  for (int attempt = 0;; ++attempt) {
    const fs::path p = target.parent_path() / fmt::format(".{}.partial-{:08x}", target.filename().string(), rd());
    std::error_code ec;
    if (!fs::exists(p, ec)) return p;
    if (attempt > 100) throw OutputError(fmt::format("{}: cannot find a free temporary name", target.string()));
  }
}

}  // namespace

struct StagedOutput::Files {
  std::map<std::string, std::ofstream> open;  // the files being appended to
};

StagedOutput::StagedOutput(const OutputOptions& options) : directory_(options.directory) {
  if (process_rank() != 0) return;  // under MPI rank 0 alone writes
  check_output_target(options);
  target_ = fs::path(options.directory);
  if (target_.filename().empty()) target_ = target_.parent_path();  // "dir/" → "dir"
  std::error_code ec;
  if (!target_.parent_path().empty()) {
    fs::create_directories(target_.parent_path(), ec);
    if (ec) throw OutputError(fmt::format("{}: cannot create the parent directory: {}", directory_, ec.message()));
  }
  const std::lock_guard<std::mutex> lock(interrupt_state().mutex);
  temporary_ = temporary_sibling(target_);
  interrupt_state().writing.push_back(temporary_);
  fs::create_directories(temporary_, ec);
  if (ec) fail("cannot create directory: " + ec.message());
  files_ = std::make_unique<Files>();
}

StagedOutput::~StagedOutput() {
  if (temporary_.empty() || committed_) return;
  const std::lock_guard<std::mutex> lock(interrupt_state().mutex);
  files_.reset();
  std::error_code ec;
  fs::remove_all(temporary_, ec);
  std::erase(interrupt_state().writing, temporary_);
}

void StagedOutput::fail(const std::string& what) {
  files_.reset();
  std::error_code ec;
  fs::remove_all(temporary_, ec);
  throw OutputError(fmt::format("{}: {}", directory_, what));
}

/// After a signal, the temporary tree (and any output committed before) goes and the process ends.
void StagedOutput::stop_if_interrupted() const {
  if (const int signal_number = interrupt_state().signal.load()) end_interrupted(interrupt_state(), signal_number);
}

std::ofstream& StagedOutput::stream(const std::string& name, bool append) {
  const fs::path file = temporary_ / name;
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  if (ec) fail(fmt::format("cannot create {}: {}", file.parent_path().lexically_relative(temporary_).string(), ec.message()));
  auto [it, inserted] = files_->open.try_emplace(name);
  if (inserted || !append) {
    it->second = std::ofstream(file, std::ios::binary);
    if (!it->second) fail(fmt::format("cannot write {}: {}", name, std::strerror(errno)));
  }
  return it->second;
}

void StagedOutput::write(const std::string& name, std::string_view content) { put(name, content, true); }

void StagedOutput::append(const std::string& name, std::string_view content) { put(name, content, false); }

void StagedOutput::put(const std::string& name, std::string_view content, bool whole) {
  if (temporary_.empty()) return;
  const std::lock_guard<std::mutex> lock(interrupt_state().mutex);
  stop_if_interrupted();
  std::ofstream& out = stream(name, !whole);
  out << content;
  if (whole) out.close();
  const bool written = static_cast<bool>(out);
  if (whole) files_->open.erase(name);  // destroys `out`
  if (!written) fail(fmt::format("cannot write {}: {}", name, std::strerror(errno)));
}

void StagedOutput::commit() {
  if (temporary_.empty()) return;
  const std::lock_guard<std::mutex> lock(interrupt_state().mutex);
  stop_if_interrupted();
  for (auto& [name, out] : files_->open) {
    out.close();
    if (!out) fail(fmt::format("cannot write {}: {}", name, std::strerror(errno)));
  }
  files_.reset();
  stop_if_interrupted();  // the last point at which a signal leaves nothing
  std::error_code ec;
  if (fs::exists(target_, ec)) {
    // --force (checked before): the old directory goes aside and is removed after the rename.
    const fs::path old = temporary_sibling(target_);
    fs::rename(target_, old, ec);
    if (ec) fail("cannot replace the existing directory: " + ec.message());
    fs::rename(temporary_, target_, ec);
    if (ec) {
      fs::rename(old, target_, ec);
      fail("cannot rename the output into place: " + ec.message());
    }
    fs::remove_all(old, ec);
  } else {
    fs::rename(temporary_, target_, ec);
    if (ec) fail("cannot rename the output into place: " + ec.message());
  }
  std::erase(interrupt_state().writing, temporary_);
  interrupt_state().committed.push_back(target_);
  committed_ = true;
}

void write_outputs(const OutputOptions& options, const OutputFiles& files) {
  StagedOutput out(options);
  for (const auto& [name, content] : files) out.write(name, content);
  out.commit();
}

void check_output_file(const std::string& option, const std::string& path, bool force) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(option + " " + path, "is a directory");
  if (!force && fs::exists(path, ec)) throw InputError(option + " " + path, "exists; use --force to replace it");
}

void write_output_file(const std::string& option, const std::string& path, const std::string& content, bool force) {
  if (process_rank() != 0) return;
  check_output_file(option, path, force);
  const fs::path target(path);
  std::error_code ec;
  if (!target.parent_path().empty()) {
    fs::create_directories(target.parent_path(), ec);
    if (ec) throw OutputError(fmt::format("{}: cannot create the parent directory: {}", path, ec.message()));
  }
  const fs::path tmp = temporary_sibling(target);
  OutputTransaction transaction(tmp);
  std::ofstream out(tmp, std::ios::binary);
  out << content;
  out.close();
  if (!out) {
    const std::string why = std::strerror(errno);
    fs::remove(tmp, ec);
    throw OutputError(fmt::format("{}: cannot write: {}", path, why));
  }
  transaction.stop_if_interrupted();
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw OutputError(fmt::format("{}: cannot rename the file into place: {}", path, ec.message()));
  }
  transaction.commit(target);
}

void handle_interrupts() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  // Never ignored, not even when the parent ignores them (as a shell does for background jobs).
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (pthread_sigmask(SIG_BLOCK, &signals, nullptr) != 0) return;
  try {
    std::thread(interrupt_thread, signals).detach();
  } catch (const std::system_error&) {
    pthread_sigmask(SIG_UNBLOCK, &signals, nullptr);  // no thread to take them: the default action
  }
}

namespace {
double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

ProgressDisplay progress_display(bool json) { return json ? ProgressDisplay::Off : ProgressDisplay::Terminal; }

Progress::Progress(std::string label, ProgressDisplay display)
    : label_(std::move(label)),
      enabled_(display == ProgressDisplay::Terminal && process_rank() == 0 && isatty(STDERR_FILENO)),
      start_(now_seconds()) {}

void Progress::operator()(std::int64_t done, std::int64_t total) {
  if (!enabled_ || total <= 0) return;
  const double elapsed = now_seconds() - start_;
  const double left = done > 0 ? elapsed * static_cast<double>(total - done) / static_cast<double>(done) : 0.0;
  std::fprintf(stderr, "\r%s %lld/%lld  %3.0f %%  ~%.0f s left   ", label_.c_str(), static_cast<long long>(done),
               static_cast<long long>(total), 100.0 * static_cast<double>(done) / static_cast<double>(total), left);
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

std::string json_text(nlohmann::json j) {
  if (j.is_object()) j["sjacert"] = {{"version", kVersion}, {"commit", kGitCommit}};
  return j.dump(2);
}

void write_json_text(nlohmann::json j, const std::string& key, std::int64_t count,
                     const std::function<nlohmann::json(std::int64_t)>& entry,
                     const std::function<void(std::string_view)>& out) {
  // A top-level key is the only place where a newline, two spaces and a quote precede it.
  constexpr std::string_view kMark = "sjacert-array-placeholder";
  j[key] = std::string(kMark);
  const std::string text = json_text(std::move(j));
  const std::string slot = fmt::format("\n  {}: \"{}\"", nlohmann::json(key).dump(), kMark);
  const std::size_t at = text.find(slot);
  if (at == std::string::npos) throw std::logic_error("write_json_text: the placeholder is not in the text");
  const std::size_t value = at + slot.size() - kMark.size() - 2;
  out(std::string_view(text).substr(0, value));
  if (count == 0) {
    out("[]");
  } else {
    out("[\n");
    for (std::int64_t i = 0; i < count; ++i) {
      const std::string item = entry(i).dump(2);
      std::string indented = "    ";
      for (char ch : item) {
        indented += ch;
        if (ch == '\n') indented += "    ";
      }
      indented += i + 1 < count ? ",\n" : "\n";
      out(indented);
    }
    out("  ]");
  }
  out(std::string_view(text).substr(at + slot.size()));
}

void add_threads_option(CLI::App& command, int& threads) {
  command.add_option("--threads", threads, "Worker threads (0 = every core); results do not depend on it")
      ->check(integer_in(0, kMaxThreads))
      ->capture_default_str();
}

}  // namespace sjacert::cli
