#include "solvers/parallel_for.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

#include "solvers/option_check.hpp"

namespace sjacert {

int resolve_threads(int requested) {
  return requested > 0 ? requested : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void ParallelForOptions::validate() const {
  option_check::require(threads >= 0, "ParallelForOptions", "threads", threads,
                        "must be at least 0 (0: every hardware thread)");
}

int parallel_for(std::int64_t count, const std::function<void(std::int64_t, int)>& body,
                 const ParallelForOptions& options) {
  options.validate();
  if (count <= 0) return 0;
  const int threads = static_cast<int>(std::min<std::int64_t>(resolve_threads(options.threads), count));
  std::atomic<std::int64_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;  // guards the error slot, the finished count and the progress callback
  std::int64_t finished = 0;
  std::int64_t error_index = std::numeric_limits<std::int64_t>::max();
  std::exception_ptr error;
  auto worker = [&](int id) {
    for (std::int64_t k; !stop.load(std::memory_order_relaxed) && (k = next.fetch_add(1)) < count;) {
      try {
        body(k, id);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (k < error_index) {
          error_index = k;
          error = std::current_exception();
        }
        stop = true;
        continue;
      }
      if (options.progress) {
        const std::lock_guard<std::mutex> lock(mutex);
        options.progress(++finished, count);
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads - 1));
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker, i);
  worker(0);
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return threads;
}

}  // namespace sjacert
