#include "analysis/simulation/batch_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <compare>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>

#include <fmt/format.h>

#include "analysis/simulation/batch_kernel.hpp"
#include "analysis/simulation/linear_split.hpp"
#include "analysis/simulation/step_stability.hpp"
#include "model/allocation.hpp"
#include "model/enum_names.hpp"
#include "model/gust.hpp"
#include "model/input_error.hpp"
#include "model/reference.hpp"
#include "model/validation.hpp"
#include "solvers/parallel_for.hpp"

namespace sjacert {

namespace {

using KernelEntry = void (*)(const batch_kernel::Model&, const batch_kernel::Grid&, const batch_kernel::Lanes&);

/// Lanes per register of each kernel: a group of lanes costs about the same whatever its width
/// (the kernel is bound by instruction throughput), so cases are handed out a group at a time.
int group_width(BatchKernel k) {
  switch (k) {
    case BatchKernel::Avx512: return 8;
    case BatchKernel::Avx2: return 4;
    default: return 2;
  }
}

KernelEntry entry(BatchKernel k) {
  switch (k) {
#ifdef SJACERT_BATCH_AVX512
    case BatchKernel::Avx512: return batch_kernel::run_avx512;
#endif
#ifdef SJACERT_BATCH_AVX2
    case BatchKernel::Avx2: return batch_kernel::run_avx2;
#endif
    default: return batch_kernel::run_generic;
  }
}

BatchKernel resolve(BatchKernel requested) {
  if (requested != BatchKernel::Auto) return requested;  // validated
  for (BatchKernel k : {BatchKernel::Avx512, BatchKernel::Avx2})
    if (batch_kernel_supported(k)) return k;
  return BatchKernel::Generic;
}

}  // namespace

/// The ETD2RK step matrices of (λ, guard pattern) pairs, formed once and shared by every group
/// and run() of one simulator, up to kShared entries (the basin search: one θ*, a few patterns);
/// beyond that each group keeps its own (a Monte Carlo study: one θ* per case), so memory stays
/// bounded by the groups in flight.
class BatchSimulator::PatternCache {
 public:
  struct Key {
    std::vector<std::uint64_t> lambda_bits;  // λ bit for bit: equal keys, equal matrices
    std::uint64_t mask = 0;
    auto operator<=>(const Key&) const = default;
  };
  /// One pattern's matrices and the blocks their rows touch (batch_kernel::StepMatrices).
  struct Matrices {
    std::vector<double> value;
    std::vector<std::uint8_t> blocks;
    batch_kernel::StepMatrices view;
  };
  using Block = std::unique_ptr<Matrices>;

  PatternCache(const Scenario& scenario, double h)
      : scenario_(scenario), K_(allocation_matrix(scenario)), h_(h), S_(4 * scenario.n()) {}

  /// The matrices of the lane with λ = lambda[0..m) and this pattern: from the shared cache, or
  /// formed into `local` (the group's) when the cache is full.
  const batch_kernel::StepMatrices* find(const double* lambda, std::uint64_t mask,
                                         std::vector<std::pair<Key, Block>>& local) {
    Key key{std::vector<std::uint64_t>(static_cast<std::size_t>(scenario_.m())), mask};
    for (int j = 0; j < scenario_.m(); ++j) std::memcpy(&key.lambda_bits[static_cast<std::size_t>(j)], lambda + j, 8);
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (auto it = shared_.find(key); it != shared_.end()) return &it->second->view;
    }
    for (const auto& [k, block] : local)
      if (k == key) return &block->view;
    Block block = form(lambda, mask);
    const std::lock_guard<std::mutex> lock(mutex_);
    if (shared_.size() < kShared) return &shared_.try_emplace(std::move(key), std::move(block)).first->second->view;
    local.emplace_back(std::move(key), std::move(block));
    return &local.back().second->view;
  }

 private:
  static constexpr std::size_t kShared = 256;

  // L_P, e^{hL_P}, hφ1, hφ2 row-major with the blocks of n columns each row touches, as
  // ClosedLoopLinearSplit forms them and Etd2rkStepper (block width n) reads them.
  Block form(const double* lambda, std::uint64_t mask) const {
    const Eigen::VectorXd l = Eigen::Map<const Eigen::VectorXd>(lambda, scenario_.m());
    const Eigen::MatrixXd L = closed_loop_pattern_linear_part(scenario_, K_, l, mask);
    const ExponentialStepMatrices M = exponential_step_matrices(L, h_, scenario_.n());
    auto block = std::make_unique<Matrices>();
    block->value.reserve(static_cast<std::size_t>(4 * S_ * S_));
    for (const Eigen::MatrixXd* part : {&L, &M.E, &M.P1, &M.P2})
      for (int i = 0; i < S_; ++i) {
        for (int j = 0; j < S_; ++j) block->value.push_back((*part)(i, j));
        block->blocks.push_back(static_cast<std::uint8_t>(row_blocks(*part, i, scenario_.n())));
      }
    block->view = {block->value.data(), block->blocks.data()};
    return block;
  }

  Scenario scenario_;
  Eigen::MatrixXd K_;
  double h_;
  int S_;
  std::mutex mutex_;
  std::map<Key, Block> shared_;
};

BatchSimulator::~BatchSimulator() = default;
BatchSimulator::BatchSimulator(BatchSimulator&&) noexcept = default;

bool batch_kernel_supported(BatchKernel k) {
  switch (k) {
    case BatchKernel::Auto:
    case BatchKernel::Generic: return true;
#if defined(SJACERT_BATCH_AVX512)
    case BatchKernel::Avx512: return __builtin_cpu_supports("avx512f");
#endif
#if defined(SJACERT_BATCH_AVX2)
    case BatchKernel::Avx2: return __builtin_cpu_supports("avx2");
#endif
    default: return false;
  }
}

std::vector<std::pair<int, int>> batch_kernel_sizes() {
  std::vector<std::pair<int, int>> out;
  for (const auto& nm : batch_kernel::kBatchKernelSizes) out.push_back({nm[0], nm[1]});
  return out;
}

void BatchSimulationOptions::validate() const {
  simulation.validate("");
  if (simulation.integrator != Integrator::Rk4 && simulation.integrator != Integrator::Exponential)
    fail_constraint("", "simulation.integrator", to_string(simulation.integrator),
                    "the batched simulation integrates with rk4 or exponential only (simulate() also has dp54)");
  require_in("", "tail_fraction", tail_fraction, 0.0, 1.0, "must lie in (0, 1]");
  require_non_negative("", "threads", threads);
  if (!batch_kernel_supported(kernel))
    fail_constraint("", "kernel", to_string(kernel), "not supported by this processor or build");
}

BatchSimulator::BatchSimulator(const Scenario& scenario, const BatchSimulationOptions& options)
    : loop_(scenario), options_(options), kernel_(BatchKernel::Auto), steps_(0), h_(0.0) {
  options_.validate();
  kernel_ = resolve(options_.kernel);
  // The grid of simulate(): the step shortened so that a whole number of steps spans T (the
  // count is bounded by simulation.max_steps, SimulationSettings::validate).
  const double T = options_.simulation.horizon;
  steps_ = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(T / options_.simulation.step - 1e-9)));
  h_ = T / static_cast<double>(steps_);
  // δ and φ at the three time points of each step, computed as Rk4Stepper forms them
  // (t + 0.5·h, t + h), by the functions ClosedLoop calls: the same bits.  The table is built
  // in parallel (sin costs about as much as a tenth of the whole simulation of a group).
  inputs_.resize(static_cast<std::size_t>(6 * steps_));
  constexpr std::int64_t kChunk = 2048;
  const std::int64_t chunks = (steps_ + kChunk - 1) / kChunk;
  const ReferenceInput& reference = scenario.reference.input;
  const Gust& gust = scenario.gust;
  const double h = h_;
  double* table = inputs_.data();
  parallel_for(
      chunks,
      [&](std::int64_t chunk, int) {
        const std::int64_t end = std::min(steps_, (chunk + 1) * kChunk);
        double last_t = std::nan(""), last_delta = 0.0, last_phi = 0.0;
        for (std::int64_t k = chunk * kChunk; k < end; ++k) {
          const double t = static_cast<double>(k) * h;
          const double times[3] = {t, t + 0.5 * h, t + h};
          for (int p = 0; p < 3; ++p) {
            // t_k + h and t_{k+1} = (k + 1)·h are often the same number: evaluate once.
            if (times[p] != last_t) {
              last_t = times[p];
              last_delta = reference_value(reference, last_t);
              last_phi = gust_value(gust, last_t);
            }
            table[6 * k + 2 * p] = last_delta;
            table[6 * k + 2 * p + 1] = last_phi;
          }
        }
      },
      {.threads = options_.threads, .progress = {}});
  final_delta_ = reference_value(reference, T);
  final_phi_ = gust_value(gust, T);
  if (options_.simulation.integrator == Integrator::Exponential) patterns_ = std::make_unique<PatternCache>(scenario, h_);
}

BatchSimulationResult BatchSimulator::run(std::span<const SjaParameters> cases) const { return run(cases, {}); }

BatchSimulationResult BatchSimulator::run(std::span<const SjaParameters> cases,
                                          std::span<const Eigen::VectorXd> initial_states) const {
  BatchSimulationResult result;
  result.kernel = kernel_;
  const int count = static_cast<int>(cases.size());
  const int m = loop_.m();
  std::vector<double> lambda, theta2;
  lambda.reserve(static_cast<std::size_t>(count * m));
  theta2.reserve(static_cast<std::size_t>(count * m));
  for (int c = 0; c < count; ++c) {
    const SjaParameters& p = cases[static_cast<std::size_t>(c)];
    if (p.theta1.size() != m || p.theta2.size() != m)
      throw InputError(fmt::format("batch case {}", c),
                       fmt::format("theta1/theta2 have {}/{} entries, expected {} (one per SJA array)",
                                   p.theta1.size(), p.theta2.size(), m));
    loop_.append_case(p, lambda, theta2);
  }
  std::vector<double> y0, e0;
  if (!initial_states.empty()) {
    if (initial_states.size() != cases.size())
      throw InputError("batch initial states", fmt::format("{} initial states for {} cases (one per case expected)",
                                                           initial_states.size(), cases.size()));
    y0.reserve(static_cast<std::size_t>(count * 4 * loop_.n()));
    e0.reserve(static_cast<std::size_t>(count * loop_.n()));
    for (int c = 0; c < count; ++c) {
      const Eigen::VectorXd& x0 = initial_states[static_cast<std::size_t>(c)];
      if (x0.size() != loop_.n())
        throw InputError(fmt::format("batch case {}", c),
                         fmt::format("initial state has {} entries, expected {} (one per plant state)", x0.size(),
                                     loop_.n()));
      loop_.append_initial_state(x0, y0, e0);
    }
  }
  std::vector<batch_kernel::LaneSummary> lanes(static_cast<std::size_t>(count));
  result.cases.resize(static_cast<std::size_t>(count));
  // The series, when recorded: simulate()'s capacity, filled in place by the kernel.
  const bool recording = options_.recording == SeriesRecording::Record;
  std::vector<batch_kernel::LaneSeries> series(recording ? static_cast<std::size_t>(count) : 0);
  if (recording) {
    const Eigen::Index capacity = record_capacity(options_.simulation);
    for (int c = 0; c < count; ++c) {
      TimeSeries& ts = result.cases[static_cast<std::size_t>(c)].series;
      ts.allocate(capacity, loop_.n(), m);
      batch_kernel::LaneSeries& ls = series[static_cast<std::size_t>(c)];
      ls = {ts.t.data(), ts.x.data(), ts.xm.data(), ts.e.data(), ts.f.data(), ts.u_d.data(), ts.u.data(),
            ts.v.data(), ts.clipped.data(), capacity, 0};
    }
  }

  batch_kernel::Grid grid;
  grid.method = patterns_ ? batch_kernel::kEtd2rk : batch_kernel::kRk4;
  grid.steps = steps_;
  grid.h = h_;
  grid.horizon = options_.simulation.horizon;
  grid.tail_start = options_.simulation.horizon * (1.0 - options_.tail_fraction);
  grid.divergence_bound = options_.simulation.divergence_bound;
  grid.inputs = inputs_.data();
  grid.record_interval = options_.simulation.record_interval;
  grid.final_delta = final_delta_;
  grid.final_phi = final_phi_;
  batch_kernel::Model model = loop_.view();
  model.fixed_sizes = options_.fixed_sizes ? 1 : 0;
  const KernelEntry kernel = entry(kernel_);

  // One parallel index per group of lanes; a group's cases are contiguous.
  const int width = group_width(kernel_);
  const int groups = (count + width - 1) / width;
  std::mutex progress_mutex;
  std::int64_t finished = 0;
  result.threads_used = parallel_for(
      groups,
      [&](std::int64_t g, int) {
        const int first = static_cast<int>(g) * width;
        batch_kernel::Lanes ln;
        ln.count = std::min(width, count - first);
        ln.lambda = lambda.data() + first * m;
        ln.theta2 = theta2.data() + first * m;
        if (!y0.empty()) {
          ln.y0 = y0.data() + first * 4 * loop_.n();
          ln.e0 = e0.data() + first * loop_.n();
        }
        ln.out = lanes.data() + first;
        if (recording) ln.series = series.data() + first;
        // ETD2RK: the group's lanes find their step matrices through the simulator's cache.
        struct GroupPatterns {
          PatternCache* cache;
          const double* lambda;
          int m;
          std::vector<std::pair<PatternCache::Key, PatternCache::Block>> local;
          std::vector<std::tuple<int, std::uint64_t, const batch_kernel::StepMatrices*>> seen;  // lookups so far
        } group{patterns_.get(), ln.lambda, m, {}, {}};
        if (patterns_) {
          ln.pattern_context = &group;
          ln.patterns = [](void* context, int c, std::uint64_t mask) {
            auto* gp = static_cast<GroupPatterns*>(context);
            for (const auto& [case_index, seen_mask, matrices] : gp->seen)
              if (case_index == c && seen_mask == mask) return matrices;
            const batch_kernel::StepMatrices* matrices = gp->cache->find(gp->lambda + c * gp->m, mask, gp->local);
            gp->seen.emplace_back(c, mask, matrices);
            return matrices;
          };
        }
        kernel(model, grid, ln);
        if (options_.progress) {
          const std::lock_guard<std::mutex> lock(progress_mutex);
          finished += ln.count;
          options_.progress(finished, count);
        }
      },
      {.threads = options_.threads, .progress = {}});

  for (int c = 0; c < count; ++c) {
    const batch_kernel::LaneSummary& l = lanes[static_cast<std::size_t>(c)];
    BatchCaseResult& r = result.cases[static_cast<std::size_t>(c)];
    r.status = l.diverged ? SimulationStatus::Diverged : SimulationStatus::Completed;
    r.summary.final_error = l.final_error;
    r.summary.tail_max_error = l.tail_max_error;
    r.summary.rms_error = l.rms_error;
    r.summary.max_error = l.max_error;
    r.summary.peak_u = l.peak_u;
    r.summary.peak_v = l.peak_v;
    r.summary.u_limit_use = l.u_limit_use;
    r.summary.v_limit_use = l.v_limit_use;
    r.summary.clipped_time = l.clipped_time;
    r.summary.end_time = l.end_time;
    r.summary.steps = l.steps;
    if (recording) r.series.truncate(series[static_cast<std::size_t>(c)].rows);
    if (l.diverged) ++result.diverged;
  }
  result.message = fmt::format("{} cases, {} diverged ({}, {} steps of {:g} s, {})", count, result.diverged,
                               patterns_ ? "exponential ETD2RK" : "RK4", steps_, h_, to_string(kernel_));
  return result;
}

BatchSimulationResult simulate_batch(const Scenario& scenario, std::span<const SjaParameters> cases,
                                     const BatchSimulationOptions& options) {
  return BatchSimulator(scenario, options).run(cases);
}

SimulationResult to_simulation_result(BatchCaseResult r, const SjaParameters& theta,
                                      const SimulationSettings& settings, StepStability step_stability) {
  SimulationResult s;
  s.status = r.status;
  s.series = std::move(r.series);
  s.step_stability = step_stability;
  s.theta = theta;
  s.settings = settings;
  s.summary = r.summary;
  if (r.status == SimulationStatus::Diverged)  // simulate()'s message
    s.message = fmt::format("diverged at t = {:.6g} s (state non-finite or beyond {:g})", r.summary.end_time,
                            settings.divergence_bound);
  return s;
}

SimulationResult simulate_batched(const Scenario& scenario, const SjaParameters& theta,
                                  const BatchSimulationOptions& options) {
  BatchSimulationOptions one = options;
  one.threads = 1;
  BatchSimulationResult r = BatchSimulator(scenario, one).run(std::span(&theta, 1));
  return to_simulation_result(std::move(r.cases.front()), theta, options.simulation,
                              RunStepCheck(scenario, options.simulation)(theta));
}

bool runs_on_batched_kernel(const Scenario& s, Integrator integrator) {
  // ETD2RK's guard pattern is a 64-bit mask (linear_split.hpp).
  return (integrator == Integrator::Rk4 || (integrator == Integrator::Exponential && s.m() <= 64)) &&
         !s.controller.sampled();
}

SimulationResult simulate_case(const Scenario& s, const SjaParameters& theta, SimulationOptions so) {
  so.settings.integrator = resolved_integrator(s, so.settings);
  if (runs_on_batched_kernel(s, so.settings.integrator)) {
    BatchSimulationOptions bo;
    bo.simulation = so.settings;
    bo.tail_fraction = so.tail_fraction;
    bo.recording = so.recording;
    return simulate_batched(s, theta, bo);
  }
  return simulate(s, theta, so);
}

}  // namespace sjacert
