#include "analysis/monte_carlo.hpp"

#include <atomic>
#include <mutex>
#include <random>
#include <thread>

#include "model/input_error.hpp"

namespace sjacert {

namespace {

/// Uniform on [0, 1) from the top 53 bits: fully specified, unlike
/// std::uniform_real_distribution, so draws are identical across standard libraries.
double uniform01(std::mt19937_64& gen) { return static_cast<double>(gen() >> 11) * 0x1.0p-53; }

void check_deviation(const Eigen::VectorXd& d, Eigen::Index m, const char* key) {
  if (d.size() != m)
    throw InputError(key, "expected " + std::to_string(m) + " entries (one per SJA array), got " +
                              std::to_string(d.size()));
  for (Eigen::Index i = 0; i < d.size(); ++i)
    if (!(d(i) >= 0.0 && d(i) < 1.0))
      throw InputError(key, "deviation " + std::to_string(d(i)) + " must lie in [0, 1)");
}

}  // namespace

MonteCarloOptions monte_carlo_options(const Scenario& s) {
  MonteCarloOptions o;
  o.cases = s.montecarlo.cases;
  o.seed = s.montecarlo.seed;
  o.theta1_deviation = s.uncertainty.theta1_deviation;
  o.theta2_deviation = s.uncertainty.theta2_deviation;
  o.tail_fraction = s.montecarlo.tail_fraction;
  o.converged_tolerance = s.montecarlo.converged_tolerance;
  return o;
}

SjaParameters draw_case(const Scenario& s, const Eigen::VectorXd& d1, const Eigen::VectorXd& d2,
                        std::uint64_t seed, std::uint64_t index) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(index), static_cast<std::uint32_t>(index >> 32)};
  std::mt19937_64 gen(seq);
  const Eigen::Index m = s.m();
  SjaParameters p{Eigen::VectorXd(m), Eigen::VectorXd(m)};
  for (Eigen::Index i = 0; i < m; ++i)
    p.theta1(i) = s.theta_hat.theta1(i) * (1.0 + d1(i) * (2.0 * uniform01(gen) - 1.0));
  for (Eigen::Index i = 0; i < m; ++i)
    p.theta2(i) = s.theta_hat.theta2(i) * (1.0 + d2(i) * (2.0 * uniform01(gen) - 1.0));
  return p;
}

MonteCarloResult run_monte_carlo(const Scenario& s, const MonteCarloOptions& options) {
  if (options.cases < 1) throw InputError("--cases", "must be at least 1");
  if (options.threads < 0) throw InputError("--threads", "must be non-negative");
  const Eigen::VectorXd d1 = options.theta1_deviation.size() ? options.theta1_deviation
                                                             : s.uncertainty.theta1_deviation;
  const Eigen::VectorXd d2 = options.theta2_deviation.size() ? options.theta2_deviation
                                                             : s.uncertainty.theta2_deviation;
  check_deviation(d1, s.m(), "--deviation (theta1)");
  check_deviation(d2, s.m(), "--deviation (theta2)");

  MonteCarloResult result;
  result.total = options.cases;
  result.seed = options.seed;
  result.theta1_deviation = d1;
  result.theta2_deviation = d2;
  result.tail_fraction = options.tail_fraction;
  result.converged_tolerance = options.converged_tolerance;
  result.cases.resize(static_cast<std::size_t>(options.cases));

  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const int threads = std::min(options.cases, options.threads > 0 ? options.threads : static_cast<int>(hw));
  result.threads_used = threads;

  SimulationOptions sim_options;
  sim_options.record_series = options.keep_series;
  sim_options.tail_fraction = options.tail_fraction;

  std::atomic<int> next{0};
  std::atomic<int> finished{0};
  std::mutex progress_mutex;
  auto worker = [&] {
    for (int k; (k = next.fetch_add(1)) < options.cases;) {
      MonteCarloCase& c = result.cases[static_cast<std::size_t>(k)];
      c.index = k;
      const SjaParameters theta = draw_case(s, d1, d2, options.seed, static_cast<std::uint64_t>(k));
      c.theta1_ratio = theta.theta1.cwiseQuotient(s.theta_hat.theta1);
      c.theta2_ratio = theta.theta2.cwiseQuotient(s.theta_hat.theta2);
      c.max_relative_deviation = std::max((c.theta1_ratio.array() - 1.0).abs().maxCoeff(),
                                          (c.theta2_ratio.array() - 1.0).abs().maxCoeff());
      c.simulation = simulate(s, theta, sim_options);
      c.converged = c.simulation.status == SimulationStatus::Completed &&
                    c.simulation.summary.tail_max_error < options.converged_tolerance;
      const int done = finished.fetch_add(1) + 1;
      if (options.progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        options.progress(done, options.cases);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();

  double worst = -1.0;
  for (const MonteCarloCase& c : result.cases) {
    if (c.converged) ++result.converged;
    if (c.simulation.status == SimulationStatus::Diverged) ++result.diverged;
    if (c.simulation.summary.tail_max_error > worst) {
      worst = c.simulation.summary.tail_max_error;
      result.worst_index = c.index;
    }
  }
  return result;
}

}  // namespace sjacert
