#include "cli/work.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>

#include <fmt/format.h>

#include "analysis/simulation/distributed_items.hpp"
#include "cli/numbers.hpp"
#include "model/input_error.hpp"
#include "solvers/distributed.hpp"
#include "solvers/parallel_for.hpp"

namespace sjacert::cli {

namespace {

constexpr const char* kBudgetVariable = "SJACERT_MEMORY_BUDGET";

std::string seconds_text(double s) {
  if (s < 120.0) return fmt::format("{:.0f} s", s);
  if (s < 7200.0) return fmt::format("{:.0f} min", s / 60.0);
  if (s < 2.0 * 86400.0) return fmt::format("{:.1f} h", s / 3600.0);
  return fmt::format("{:.3g} days", s / 86400.0);
}

std::string bytes_text(double b) {
  if (b < 1e6) return fmt::format("{:.0f} kB", b / 1e3);
  if (b < 1e9) return fmt::format("{:.0f} MB", b / 1e6);
  return fmt::format("{:.3g} GB", b / 1e9);
}

}  // namespace

double memory_budget() {
  const char* value = std::getenv(kBudgetVariable);
  if (!value || !*value) return kDefaultMemoryBudget;
  std::string text = value;
  double scale = 1.0;
  const char suffix = static_cast<char>(std::toupper(static_cast<unsigned char>(text.back())));
  if (const std::string_view units = "KMGT"; units.find(suffix) != std::string_view::npos) {
    for (char u : units) {
      scale *= 1e3;
      if (u == suffix) break;
    }
    text.pop_back();
  }
  std::string why;
  const auto v = parse_number(text, &why);
  if (!v || !(*v > 0.0))
    throw InputError(kBudgetVariable, fmt::format("'{}' is not a memory size (bytes, or a number with K, M, G or T: "
                                                  "16G){}",
                                                  value, v ? "" : ": " + why));
  return *v * scale;
}

double run_cores(int threads) {
  return static_cast<double>(resolve_threads(threads_per_process(threads))) * static_cast<double>(process_count());
}

void check_work(std::string_view command, const WorkEstimate& w) {
  const double budget = memory_budget();
  if (w.bytes > budget)
    throw InputError(w.option, fmt::format("{} would need about {} of memory, above the memory budget of {} ({}): {}",
                                           w.what, bytes_text(w.bytes), bytes_text(budget), kBudgetVariable, w.reduce));
  if (process_rank() != 0 || !(w.seconds > kAnnounceSeconds || w.bytes > kAnnounceBytes)) return;
  const std::string memory = w.bytes >= 1e6 ? " and " + bytes_text(w.bytes) + " of memory" : std::string();
  std::fprintf(stderr, "sjacert %.*s: a large run: %s, about %s%s (an estimate); %s\n", static_cast<int>(command.size()),
               command.data(), w.what.c_str(), seconds_text(w.seconds).c_str(), memory.c_str(), w.reduce.c_str());
  std::fflush(stderr);
}

}  // namespace sjacert::cli
