/// The Monte Carlo figures: the study streamed case by case (MonteCarloFigureStream), its bands
/// and its band table.
#include "reports/simulation_figures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <tuple>

#include <fmt/format.h>

#include "model/validation.hpp"
#include "reports/figure_views.hpp"
#include "solvers/parallel_for.hpp"

namespace sjacert {

using namespace figure_views;

namespace {

/// Linear interpolation between order statistics (the "type 7" quantile); `v` is reordered.
double quantile(std::vector<double>& v, double q) {
  const double h = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(lo), v.end());
  const double a = v[lo];
  if (lo + 1 >= v.size()) return a;
  const double b = *std::min_element(v.begin() + static_cast<std::ptrdiff_t>(lo) + 1, v.end());
  return a + (h - static_cast<double>(lo)) * (b - a);
}

/// A well-mixed 64-bit hash of a case index (the splitmix64 finaliser): the quantile sample is the
/// completed cases of the smallest hashes, a uniform sample that depends on the indices alone.
std::uint64_t index_hash(std::int64_t index) {
  std::uint64_t z = static_cast<std::uint64_t>(index) + 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

}  // namespace

void MonteCarloFigureOptions::validate() const {
  require_at_least("", "trace_limit", static_cast<double>(trace_limit), 0.0);
  require_at_least("", "worst_cases", worst_cases, 0.0);
  require_at_least("", "diverged_notes", diverged_notes, 0.0);
  require_at_least("", "quantile_sample", static_cast<double>(quantile_sample), 1.0);
  require_positive("", "quantile_sample_bytes", quantile_sample_bytes);
  require_finite("", "quantile_sample_bytes", quantile_sample_bytes);
}

struct MonteCarloFigureStream::State {
  const Scenario* scenario = nullptr;
  MonteCarloFigureOptions options;
  SignalSet ids;
  std::int64_t cases = 0;      // added with a series
  int stopped = 0;             // of them, not completed
  std::int64_t completed = 0;  // of them, completed
  // The kept runs by case index: every case up to trace_limit, then the first case, the worst
  // completed ones and the first stopped ones.
  std::map<std::int64_t, SimulationResult> kept;
  std::int64_t first_index = std::numeric_limits<std::int64_t>::max();
  std::vector<std::pair<double, std::int64_t>> worst;  // (max ||e||, index), best first
  std::vector<std::int64_t> first_stopped;             // up to diverged_notes, ascending
  // Per-time statistics of the completed cases, on the grid of the first completed one.
  std::int64_t grid_index = std::numeric_limits<std::int64_t>::max();
  Eigen::VectorXd grid;
  Eigen::Index samples = 0;  // min over the completed cases
  std::vector<std::vector<double>> min, max;  // [signal][sample]
  std::vector<double> positive_min;           // of ||e|| over its positive values, per sample
  // The quantile sample: a max-heap of (hash, index, slot) and the slots' values [signal*samples + k].
  std::vector<std::tuple<std::uint64_t, std::int64_t, std::size_t>> heap;
  std::vector<std::vector<double>> slots;
  std::size_t sample_limit = 0;  // set by the first completed case
  std::vector<double> scratch;
  // Every signal's bands, computed once for the figures and the table together (add() drops them).
  std::mutex bands_mutex;
  std::optional<std::vector<MonteCarloBands>> bands;

  bool needed(std::int64_t index) const {
    if (cases <= options.trace_limit || index == first_index) return true;
    for (const auto& w : worst)
      if (w.second == index) return true;
    return std::find(first_stopped.begin(), first_stopped.end(), index) != first_stopped.end();
  }
  void prune() {
    for (auto it = kept.begin(); it != kept.end();) it = needed(it->first) ? std::next(it) : kept.erase(it);
  }
};

MonteCarloFigureStream::MonteCarloFigureStream(const Scenario& scenario, MonteCarloFigureOptions options)
    : state_(std::make_unique<State>()) {
  options.validate();
  State& st = *state_;
  st.scenario = &scenario;
  st.options = options;
  st.ids = SignalSet{scenario.n(), scenario.m()};
  st.min.resize(static_cast<std::size_t>(st.ids.count()));
  st.max.resize(static_cast<std::size_t>(st.ids.count()));
}

MonteCarloFigureStream::~MonteCarloFigureStream() = default;

std::int64_t MonteCarloFigureStream::cases() const { return state_->cases; }
std::int64_t MonteCarloFigureStream::quantile_cases() const { return static_cast<std::int64_t>(state_->heap.size()); }

double MonteCarloFigureStream::bytes() const {
  const State& st = *state_;
  double b = 0.0;
  for (const auto& [index, r] : st.kept) {
    const TimeSeries& t = r.series;
    b += 8.0 * static_cast<double>(t.t.size() + t.x.size() + t.xm.size() + t.e.size() + t.f.size() + t.u_d.size() +
                                   t.u.size() + t.v.size()) + static_cast<double>(t.clipped.size());
  }
  for (const auto& v : st.slots) b += 8.0 * static_cast<double>(v.size());
  b += 16.0 * static_cast<double>(st.ids.count()) * static_cast<double>(st.samples);
  return b;
}

void MonteCarloFigureStream::add(const MonteCarloCase& c) { add(std::span(&c, 1), 1); }

void MonteCarloFigureStream::add(std::span<const MonteCarloCase> slice, int threads) {
  State& st = *state_;
  {
    const std::lock_guard<std::mutex> lock(st.bands_mutex);
    st.bands.reset();
  }
  const int signals = st.ids.count();
  // First, case by case: the kept runs, the worst, the grid and the quantile slot of each.
  constexpr std::size_t kNoSlot = std::numeric_limits<std::size_t>::max();
  struct Work {
    const TimeSeries* series;
    std::size_t slot;  // in st.slots (kNoSlot: not in the sample)
  };
  std::vector<Work> work;
  for (const MonteCarloCase& c : slice) {
    const SimulationResult& r = c.simulation;
    const TimeSeries& ts = r.series;
    if (ts.samples() == 0) continue;
    ++st.cases;
    bool keep = st.cases <= st.options.trace_limit;
    if (c.index < st.first_index) {
      st.first_index = c.index;
      keep = true;
    }
    if (r.status != SimulationStatus::Completed) {
      ++st.stopped;
      auto& fs = st.first_stopped;
      if (static_cast<int>(fs.size()) < st.options.diverged_notes || (!fs.empty() && c.index < fs.back())) {
        fs.insert(std::lower_bound(fs.begin(), fs.end(), c.index), c.index);
        if (static_cast<int>(fs.size()) > st.options.diverged_notes) fs.pop_back();
        keep = keep || std::find(fs.begin(), fs.end(), c.index) != fs.end();
      }
      if (keep) st.kept[c.index] = r;
      continue;
    }
    ++st.completed;
    // The worst: by decreasing max ||e||, the lower index first among equals.
    const std::pair<double, std::int64_t> key{r.summary.max_error, c.index};
    auto before = [](const std::pair<double, std::int64_t>& a, const std::pair<double, std::int64_t>& b) {
      return a.first > b.first || (a.first == b.first && a.second < b.second);
    };
    auto& w = st.worst;
    const auto at = std::lower_bound(w.begin(), w.end(), key, before);
    if (at - w.begin() < st.options.worst_cases) {
      w.insert(at, key);
      if (static_cast<int>(w.size()) > st.options.worst_cases) w.pop_back();
      keep = true;
    }
    if (keep) st.kept[c.index] = r;
    // The grid: that of the lowest completed index (the cases of one study share it).
    if (st.grid.size() == 0 || c.index < st.grid_index) {
      if (st.grid.size() == 0) {
        st.samples = ts.samples();
        for (int id = 0; id < signals; ++id) {
          st.min[static_cast<std::size_t>(id)].assign(static_cast<std::size_t>(st.samples), std::numeric_limits<double>::infinity());
          st.max[static_cast<std::size_t>(id)].assign(static_cast<std::size_t>(st.samples), -std::numeric_limits<double>::infinity());
        }
        st.positive_min.assign(static_cast<std::size_t>(st.samples), std::numeric_limits<double>::infinity());
        const double per_case = 8.0 * (static_cast<double>(signals) * static_cast<double>(ts.samples()) + 1.0);
        const double fit = std::min(1e12, std::max(100.0, std::floor(st.options.quantile_sample_bytes / per_case)));
        st.sample_limit = static_cast<std::size_t>(
            std::max<std::int64_t>(1, std::min<std::int64_t>(st.options.quantile_sample, static_cast<std::int64_t>(fit))));
      }
      st.grid_index = c.index;
      st.grid = ts.t;
    }
    st.samples = std::min(st.samples, ts.samples());
    // Into the quantile sample when its hash is among the smallest sample_limit ones.
    const std::uint64_t h = index_hash(c.index);
    std::size_t slot = kNoSlot;
    if (st.heap.size() < st.sample_limit) {
      st.slots.emplace_back();
      st.heap.emplace_back(h, c.index, st.slots.size() - 1);
      std::push_heap(st.heap.begin(), st.heap.end());
      slot = st.slots.size() - 1;
    } else if (std::pair{h, c.index} < std::pair{std::get<0>(st.heap.front()), std::get<1>(st.heap.front())}) {
      std::pop_heap(st.heap.begin(), st.heap.end());
      const std::size_t s = std::get<2>(st.heap.back());
      st.heap.back() = {h, c.index, s};
      std::push_heap(st.heap.begin(), st.heap.end());
      slot = s;
      // A slot refilled in this slice by an earlier case: that case's values are not wanted.
      for (Work& earlier : work)
        if (earlier.slot == slot) earlier.slot = kNoSlot;
    }
    if (slot != kNoSlot) {
      std::vector<double>& values = st.slots[slot];
      values.resize(static_cast<std::size_t>(signals) * static_cast<std::size_t>(ts.samples()) + 1);
      values.back() = static_cast<double>(ts.samples());
    }
    work.push_back({&ts, slot});
  }
  if (st.cases > st.options.trace_limit) st.prune();
  if (work.empty()) return;
  // Then signal by signal (in parallel; each signal's statistics in case order): min, max, the
  // range and the sample's values.
  const std::size_t longest = std::max_element(work.begin(), work.end(), [](const Work& a, const Work& b) {
                                return a.series->samples() < b.series->samples();
                              })->series->samples();
  const int workers = resolve_threads(threads);
  std::vector<std::vector<double>> scratch(static_cast<std::size_t>(workers));
  parallel_for(
      signals,
      [&](std::int64_t signal, int worker) {
        const auto id = static_cast<int>(signal);
        std::vector<double>& values = scratch[static_cast<std::size_t>(worker)];
        values.resize(longest);
        auto& lo = st.min[static_cast<std::size_t>(id)];
        auto& hi = st.max[static_cast<std::size_t>(id)];
        for (const Work& w : work) {
          const TimeSeries& ts = *w.series;
          const Eigen::Index samples = ts.samples();
          double* v = values.data();
          st.ids.values(ts, id, samples, v);
          const std::size_t common = std::min(lo.size(), static_cast<std::size_t>(samples));
          for (std::size_t k = 0; k < common; ++k) {
            lo[k] = std::min(lo[k], v[k]);
            hi[k] = std::max(hi[k], v[k]);
          }
          if (id == st.ids.norm())  // the log-scale figure's range: positive values only
            for (std::size_t k = 0; k < common; ++k)
              if (v[k] > 0.0) st.positive_min[k] = std::min(st.positive_min[k], v[k]);
          if (w.slot != kNoSlot)
            std::copy(v, v + samples, st.slots[w.slot].data() + static_cast<std::size_t>(id) * static_cast<std::size_t>(samples));
        }
      },
      {.threads = workers, .progress = {}});
}


MonteCarloBands MonteCarloFigureStream::bands(int id) const {
  State& st = *state_;
  const std::lock_guard<std::mutex> lock(st.bands_mutex);
  if (!st.bands) {
    // The signals side by side: each one's bands depend on the cases alone.
    std::vector<MonteCarloBands> all(static_cast<std::size_t>(st.ids.count()));
    parallel_for(
        st.ids.count(), [&](std::int64_t k, int) { all[static_cast<std::size_t>(k)] = compute_bands(static_cast<int>(k)); },
        {});
    st.bands = std::move(all);
  }
  return (*st.bands)[static_cast<std::size_t>(id)];
}

MonteCarloBands MonteCarloFigureStream::compute_bands(int id) const {
  const State& st = *state_;
  Bands b;
  if (st.completed == 0) return b;
  b.runs = static_cast<std::size_t>(st.completed);
  const auto i = static_cast<std::size_t>(id);
  std::vector<double> values(st.heap.size());
  for (Eigen::Index k = 0; k < st.samples; ++k) {
    for (std::size_t c = 0; c < st.heap.size(); ++c) {
      const std::vector<double>& slot = st.slots[std::get<2>(st.heap[c])];
      const auto own = static_cast<std::size_t>(slot.back());
      values[c] = slot[i * own + static_cast<std::size_t>(k)];
    }
    const auto kk = static_cast<std::size_t>(k);
    b.t.push_back(st.grid(k));
    b.min.push_back(st.min[i][kk]);
    b.max.push_back(st.max[i][kk]);
    b.p05.push_back(quantile(values, 0.05));
    b.median.push_back(quantile(values, 0.5));
    b.p95.push_back(quantile(values, 0.95));
  }
  return b;
}

Figures MonteCarloFigureStream::figures(double horizon) const {
  const State& st = *state_;
  StudyView view;
  for (const auto& [index, r] : st.kept) view.runs.push_back({&r, fmt::format("case {}", index)});
  view.total = st.cases;
  view.diverged_total = st.stopped;
  view.band_mode = st.cases > st.options.trace_limit;
  view.completed = st.completed;
  view.quantile_cases = static_cast<std::int64_t>(st.heap.size());
  view.bands = [this](int id) { return bands(id); };
  // Each signal's range over every sample of the completed cases, from the per-time min and max
  // (the cases of a study share their time grid; completed runs are finite).
  std::vector<Range> ranges(static_cast<std::size_t>(st.ids.count()));
  for (std::size_t id = 0; id < ranges.size(); ++id) {
    Range& rg = ranges[id];
    for (std::size_t k = 0; k < st.min[id].size(); ++k) {
      for (const double x : {st.min[id][k], st.max[id][k]})
        if (std::isfinite(x)) {
          rg.lo = std::min(rg.lo, x);
          rg.hi = std::max(rg.hi, x);
          if (x > 0.0) rg.pos_hi = std::max(rg.pos_hi, x);
        }
      if (id == static_cast<std::size_t>(st.ids.norm()) && std::isfinite(st.positive_min[k]))
        rg.pos_lo = std::min(rg.pos_lo, st.positive_min[k]);
    }
  }
  view.range = [&ranges](int id) -> const Range& { return ranges[static_cast<std::size_t>(id)]; };
  return figures_for(*st.scenario, horizon, view, st.options);
}

std::string MonteCarloFigureStream::bands_csv() const {
  const State& st = *state_;
  if (st.completed == 0) return {};
  std::vector<Bands> all;
  for (int id = 0; id < st.ids.count(); ++id) all.push_back(bands(id));
  std::string out;
  if (static_cast<std::int64_t>(st.heap.size()) < st.completed)
    out += fmt::format("# min and max over the {} completed cases; p05, median and p95 over a uniform sample of {} of "
                       "them (sampled)\n",
                       st.completed, st.heap.size());
  out += "t";
  for (int id = 0; id < st.ids.count(); ++id)
    for (const char* q : {"min", "p05", "median", "p95", "max"}) out += fmt::format(",{}_{}", st.ids.name(id), q);
  out += "\n";
  const std::size_t rows = all.front().t.size();
  for (std::size_t k = 0; k < rows; ++k) {
    out += fmt::format("{:.17g}", all.front().t[k]);
    for (const Bands& b : all)
      out += fmt::format(",{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}", b.min[k], b.p05[k], b.median[k], b.p95[k], b.max[k]);
    out += "\n";
  }
  return out;
}

Figures monte_carlo_figures(const Scenario& sc, const MonteCarloResult& r, const MonteCarloFigureOptions& options) {
  MonteCarloFigureStream stream(sc, options);
  stream.add(std::span(r.cases), 0);  // the same as one at a time, on every core
  return stream.figures(r.simulation.horizon);
}

std::string monte_carlo_bands_csv(const Scenario& sc, const MonteCarloResult& r, const MonteCarloFigureOptions& options) {
  MonteCarloFigureStream stream(sc, options);
  stream.add(std::span(r.cases), 0);  // the same as one at a time, on every core
  return stream.bands_csv();
}

}  // namespace sjacert
