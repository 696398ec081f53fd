#include "reports/simulation_figures.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <tuple>

#include <fmt/format.h>

#include "model/gust.hpp"
#include "model/sja_actuator.hpp"
#include "reports/plot.hpp"
#include "solvers/parallel_for.hpp"

namespace sjacert {

namespace {

std::vector<double> column(const Eigen::MatrixXd& M, Eigen::Index j) {
  std::vector<double> v(static_cast<std::size_t>(M.rows()));
  for (Eigen::Index k = 0; k < M.rows(); ++k) v[static_cast<std::size_t>(k)] = M(k, j);
  return v;
}

std::vector<double> to_std(const Eigen::VectorXd& x) { return {x.data(), x.data() + x.size()}; }

/// The simulations to draw (one for `simulate`, all cases for `montecarlo`).
struct Run {
  const SimulationResult* result;
  std::string name;     ///< "case 7" (or the scenario name for a single run)
};

bool diverged(const Run& run) { return run.result->status != SimulationStatus::Completed; }

std::string stop_note(const Run& run) {
  const char* what = run.result->status == SimulationStatus::Diverged ? "diverged" : "stopped (step budget)";
  return fmt::format("{} {} at t = {:.3g} s", run.name, what, run.result->summary.end_time);
}

std::string subtitle(const Scenario& sc, std::size_t runs) {
  return runs == 1 ? sc.name : fmt::format("{}, {} cases", sc.name, runs);
}

/// One scalar signal of a recorded series at sample k.
using Signal = std::function<double(const TimeSeries&, Eigen::Index)>;

/// The signals of the bands, by id: ||e|| (0), e_i (1..n), u_j (n+1..n+m), v_j (n+m+1..n+2m).
struct SignalSet {
  int n = 0, m = 0;
  int count() const { return 1 + n + 2 * m; }
  int norm() const { return 0; }
  int e(int i) const { return 1 + i; }
  int u(int j) const { return 1 + n + j; }
  int v(int j) const { return 1 + n + m + j; }
  /// Writes signal `id` of every sample of `ts` (its first `samples`) to out[0..samples).
  void values(const TimeSeries& ts, int id, Eigen::Index samples, double* out) const {
    if (id == 0) {
      for (Eigen::Index k = 0; k < samples; ++k) out[k] = ts.e.row(k).norm();
      return;
    }
    const Eigen::MatrixXd& M = id <= n ? ts.e : id <= n + m ? ts.u : ts.v;
    const Eigen::Index col = id <= n ? id - 1 : id <= n + m ? id - 1 - n : id - 1 - n - m;
    for (Eigen::Index k = 0; k < samples; ++k) out[k] = M(k, col);
  }
  std::string name(int id) const {
    if (id == 0) return "norm_e";
    if (id <= n) return fmt::format("e{}", id);
    if (id <= n + m) return fmt::format("u{}", id - n);
    return fmt::format("v{}", id - n - m);
  }
};

using Bands = MonteCarloBands;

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

/// The range of one signal over every sample of the completed runs.
struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  double pos_lo = std::numeric_limits<double>::infinity(), pos_hi = -std::numeric_limits<double>::infinity();
};

/// The drawn study: the runs whose traces appear (every case in trace mode; the first case, the
/// worst and the first stopped ones in band mode), in case order, and the statistics of all.
struct StudyView {
  std::vector<Run> runs;
  std::int64_t total = 0;     ///< the cases drawn from
  int diverged_total = 0;     ///< of them, the runs that did not complete
  bool band_mode = false;
  std::function<Bands(int)> bands;          ///< by signal id
  std::function<const Range&(int)> range;   ///< by signal id
  std::int64_t quantile_cases = 0, completed = 0;
};

/// The series of one run for one signal.
PlotSeries trace(const Run& run, const Signal& signal) {
  PlotSeries s;
  const TimeSeries& ts = run.result->series;
  s.x = to_std(ts.t);
  s.y.resize(static_cast<std::size_t>(ts.samples()));
  for (Eigen::Index k = 0; k < ts.samples(); ++k) s.y[static_cast<std::size_t>(k)] = signal(ts, k);
  return s;
}

/// The plotted y range around the completed runs (diverged traces would squash everything else;
/// they are clipped at the frame and carry their note instead).  Nothing when no run diverged or
/// every run did.
std::optional<std::pair<double, double>> padded_range(double lo, double hi, bool any_diverged, bool log_scale,
                                                      const std::vector<double>& extra) {
  if (!any_diverged || !std::isfinite(lo)) return std::nullopt;
  for (double v : extra) { lo = std::min(lo, v); hi = std::max(hi, v); }
  if (log_scale) return std::pair{lo / 2.0, hi * 50.0};  // room above for the diverging traces
  const double pad = 0.08 * std::max(hi - lo, 1e-12);
  return std::pair{lo - pad, hi + pad};
}

/// padded_range over the runs' samples of `signal` (trace mode, where every run is at hand).
std::optional<std::pair<double, double>> completed_range(const std::vector<Run>& runs, const Signal& signal,
                                                         bool log_scale, const std::vector<double>& extra) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  bool any_diverged = false;
  for (const Run& r : runs) {
    if (diverged(r)) { any_diverged = true; continue; }
    const TimeSeries& ts = r.result->series;
    for (Eigen::Index k = 0; k < ts.samples(); ++k) {
      const double v = signal(ts, k);
      if (!std::isfinite(v) || (log_scale && v <= 0.0)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  return padded_range(lo, hi, any_diverged, log_scale, extra);
}

/// The y range of signal `id` (band mode: from the statistics of every case).
std::optional<std::pair<double, double>> view_range(const StudyView& view, int id, const Signal& signal,
                                                    bool log_scale, const std::vector<double>& extra) {
  if (!view.band_mode) return completed_range(view.runs, signal, log_scale, extra);
  const Range& r = view.range(id);
  return log_scale ? padded_range(r.pos_lo, r.pos_hi, view.diverged_total > 0, true, extra)
                   : padded_range(r.lo, r.hi, view.diverged_total > 0, false, extra);
}

/// The largest transient of a run: max ‖e‖ over it.  The worst traces are chosen by it, not by
/// the tail error, which for converged runs sits at the numerical floor and ranks noise.
double transient(const Run& r) { return r.result->summary.max_error; }

/// Runs sorted by decreasing transient among the completed ones.
std::vector<const Run*> worst_runs(const std::vector<Run>& runs, int count) {
  std::vector<const Run*> done;
  for (const Run& r : runs)
    if (!diverged(r)) done.push_back(&r);
  std::stable_sort(done.begin(), done.end(), [](const Run* a, const Run* b) { return transient(*a) > transient(*b); });
  if (static_cast<int>(done.size()) > count) done.resize(static_cast<std::size_t>(count));
  return done;
}

/// One signal group of a figure: the signals drawn in one colour each (e.g. u of arrays 1–3).
struct Channel {
  Signal signal;
  std::string label;  ///< "array 1", "e1", ...
  int color;
  int id;             ///< the signal's id (SignalSet)
};

/// Adds every trace (trace mode) or the bands, worst and diverged cases (band mode) of each
/// channel to `spec`.
void add_runs(PlotSpec& spec, const StudyView& view, const std::vector<Channel>& channels,
              const MonteCarloFigureOptions& options) {
  const std::vector<Run>& runs = view.runs;
  const int diverged_total = view.diverged_total;
  if (!view.band_mode) {
    for (const Channel& ch : channels) {
      bool first = true;
      int notes = 0;
      for (const Run& run : runs) {
        PlotSeries s = trace(run, ch.signal);
        s.color = ch.color;
        if (first && channels.size() > 1) s.label = ch.label;
        first = false;
        if (diverged(run) && notes < options.diverged_notes && &ch == &channels.front()) {
          s.end_note = stop_note(run);
          ++notes;
        }
        spec.series.push_back(std::move(s));
      }
    }
    if (diverged_total > options.diverged_notes)
      spec.notes.push_back(fmt::format("{} of {} cases diverged; the first {} are annotated", diverged_total, runs.size(),
                                       options.diverged_notes));
    return;
  }
  // Band mode.
  const std::vector<const Run*> worst = worst_runs(runs, options.worst_cases);
  std::size_t completed = 0;
  for (const Channel& ch : channels) {
    const Bands b = view.bands(ch.id);
    completed = b.runs;
    if (b.t.empty()) continue;
    const std::string suffix = channels.size() > 1 ? ch.label + ": " : std::string();
    spec.bands.push_back({b.t, b.min, b.max, suffix + "min-max", ch.color, 0.12});
    spec.bands.push_back({b.t, b.p05, b.p95, suffix + "5-95 %", ch.color, 0.32});
    PlotSeries med;
    med.x = b.t;
    med.y = b.median;
    med.color = ch.color;
    med.width = 1.6;
    med.label = suffix + "median";
    spec.series.push_back(std::move(med));
  }
  // The worst cases, solid and thin (a dashed line of a noisy signal becomes thousands of
  // dashes): one colour per case when there is one channel; with several channels only the
  // worst case, in each channel's colour.
  const std::size_t shown = channels.size() > 1 ? std::min<std::size_t>(1, worst.size()) : worst.size();
  for (std::size_t w = 0; w < shown; ++w) {
    for (std::size_t c = 0; c < channels.size(); ++c) {
      PlotSeries s = trace(*worst[w], channels[c].signal);
      s.width = 0.8;
      s.color = channels.size() > 1 ? channels[c].color : 5 + static_cast<int>(w);
      if (c == 0)
        s.label = fmt::format("{} (max ||e|| {:.3g}, rank {}{})", worst[w]->name, transient(*worst[w]), w + 1,
                              channels.size() > 1 ? "; thin lines" : "");
      spec.series.push_back(std::move(s));
    }
  }
  int drawn = 0;
  for (const Run& run : runs) {
    if (!diverged(run) || drawn >= options.diverged_notes) continue;
    for (std::size_t c = 0; c < channels.size(); ++c) {
      PlotSeries s = trace(run, channels[c].signal);
      s.color = channels.size() > 1 ? channels[c].color : 13;
      s.width = 1.0;
      if (c == 0) s.end_note = stop_note(run);
      spec.series.push_back(std::move(s));
    }
    ++drawn;
  }
  const std::string sampled =
      view.quantile_cases < view.completed
          ? fmt::format("; 5-95 % and median over a uniform sample of {} of them (sampled)", view.quantile_cases)
          : std::string();
  spec.notes.push_back(fmt::format(
      "{} cases: bands over the {} that completed (min-max, 5-95 %, median per time){}; the {} largest transient(s) "
      "max ||e|| drawn{}",
      view.total, completed, sampled, shown,
      diverged_total > 0 ? fmt::format("; {} diverged ({} drawn)", diverged_total, drawn) : std::string()));
}

/// One figure of a signal (u or v) for arrays [first, last).
std::string array_signal_figure(const Scenario& sc, const StudyView& view,
                                const Eigen::MatrixXd TimeSeries::*signal, int first, int last,
                                const std::string& what, const std::string& unit, int figure,
                                const MonteCarloFigureOptions& options, bool guard_limits) {
  const SignalSet ids{sc.n(), sc.m()};
  PlotSpec spec;
  spec.title = fmt::format("Fig. {}: {} of {} ({})", figure, what,
                           last == first + 1 ? fmt::format("array {}", last) : fmt::format("arrays {}-{}", first + 1, last),
                           subtitle(sc, static_cast<std::size_t>(view.total)));
  spec.x_label = "t [s]";
  spec.y_label = fmt::format("{} [{}]", what, unit);
  std::vector<Channel> channels;
  std::vector<double> limits;
  for (int j = first; j < last; ++j) {
    channels.push_back({[signal, j](const TimeSeries& ts, Eigen::Index k) { return (ts.*signal)(k, j); },
                        fmt::format("array {}", j + 1), 2 + (j - first), what == "u" ? ids.u(j) : ids.v(j)});
    if (guard_limits) {
      // (6) keeps θ̂2 − u_d ≥ ε_sat, so v = θ̂1/(θ̂2 − u_d) ≤ θ̂1/ε_sat.
      const double limit = sc.theta_hat.theta1(j) / sc.controller.epsilon_sat;
      spec.levels.push_back({limit, fmt::format("guard limit \u03b8\u03021/\u03b5_sat = {:.4g} (array {})", limit, j + 1),
                             2 + (j - first)});
      limits.push_back(limit);
    }
  }
  // The physical limits (sja.u_limit: ±, sja.v_limit), each distinct value once.
  const Eigen::VectorXd& physical = what == "u" ? sc.u_limit : sc.v_limit;
  if (physical.size()) {
    std::vector<double> drawn;
    for (int j = first; j < last; ++j) {
      const double limit = physical(j);
      if (std::find(drawn.begin(), drawn.end(), limit) != drawn.end()) continue;
      drawn.push_back(limit);
      const std::string key = what == "u" ? "sja.u_limit" : "sja.v_limit";
      spec.levels.push_back({limit, fmt::format("{} = {:.4g}", key, limit), -1});
      limits.push_back(limit);
      if (what == "u") {
        spec.levels.push_back({-limit, fmt::format("-{} = {:.4g}", key, limit), -1});
        limits.push_back(-limit);
      }
    }
  }
  add_runs(spec, view, channels, options);
  if (view.band_mode && last == first + 1) {
    spec.y_range = view_range(view, channels.front().id, channels.front().signal, false, limits);
    return render_svg(spec);
  }
  const Signal any = [&](const TimeSeries& ts, Eigen::Index k) {
    double v = -std::numeric_limits<double>::infinity();
    for (int j = first; j < last; ++j) v = std::max(v, (ts.*signal)(k, j));
    return v;
  };
  const Signal low = [&](const TimeSeries& ts, Eigen::Index k) {
    double v = std::numeric_limits<double>::infinity();
    for (int j = first; j < last; ++j) v = std::min(v, (ts.*signal)(k, j));
    return v;
  };
  auto hi = completed_range(view.runs, any, false, limits), lo = completed_range(view.runs, low, false, limits);
  if (hi && lo) spec.y_range = std::pair{lo->first, hi->second};
  return render_svg(spec);
}

Figures figures_for(const Scenario& sc, double horizon, const StudyView& view, const MonteCarloFigureOptions& options) {
  Figures out;
  out.emplace_back("fig2_sja_curve.svg", sja_curve_figure(sc));
  if (sc.gust.enabled) out.emplace_back("fig3_gust.svg", gust_figure(sc, horizon));
  const std::vector<Run>& runs = view.runs;
  if (runs.empty()) return out;
  const int n = sc.n(), m = sc.m();
  const SignalSet ids{n, m};
  const auto total = static_cast<std::size_t>(view.total);

  {  // Fig. 4: tracking error norm (log scale) and each component.
    PlotSpec spec;
    spec.title = fmt::format("Fig. 4: tracking error ||e|| ({})", subtitle(sc, total));
    spec.x_label = "t [s]";
    spec.y_label = fmt::format("||e|| [{}]", sc.state_units);
    spec.log_y = true;
    const Signal norm = [](const TimeSeries& ts, Eigen::Index k) { return ts.e.row(k).norm(); };
    add_runs(spec, view, {{norm, "||e||", 3, ids.norm()}}, options);
    spec.y_range = view_range(view, ids.norm(), norm, true, {});
    out.emplace_back("fig4_error_norm.svg", render_svg(spec));
    for (int i = 0; i < n; ++i) {
      PlotSpec c;
      c.title = fmt::format("Fig. 4: tracking error e{} ({})", i + 1, subtitle(sc, total));
      c.x_label = "t [s]";
      c.y_label = fmt::format("e{} [{}]", i + 1, sc.state_units);
      const Signal comp = [i](const TimeSeries& ts, Eigen::Index k) { return ts.e(k, i); };
      add_runs(c, view, {{comp, fmt::format("e{}", i + 1), 2, ids.e(i)}}, options);
      c.y_range = view_range(view, ids.e(i), comp, false, {});
      out.emplace_back(fmt::format("fig4_error_e{}.svg", i + 1), render_svg(c));
    }
  }
  // Figs. 5-6 (u) and 7-8 (v): the first half of the arrays, then the rest; with bands, one
  // panel per array (the bands of several arrays over each other cannot be read).
  const int half = (m + 1) / 2;
  struct Group {
    const Eigen::MatrixXd TimeSeries::*signal;
    std::string what, unit;
    int figure;
    bool guard;
  };
  for (const Group& g : {Group{&TimeSeries::u, "u", "deg", 5, false}, Group{&TimeSeries::v, "v", "V^2", 7, true}}) {
    if (view.band_mode) {
      for (int j = 0; j < m; ++j) {
        const int figure = g.figure + (j < half ? 0 : 1);
        out.emplace_back(fmt::format("fig{}_{}_array{}.svg", figure, g.what, j + 1),
                         array_signal_figure(sc, view, g.signal, j, j + 1, g.what, g.unit, figure, options, g.guard));
      }
      continue;
    }
    out.emplace_back(fmt::format("fig{}_{}_first.svg", g.figure, g.what),
                     array_signal_figure(sc, view, g.signal, 0, half, g.what, g.unit, g.figure, options, g.guard));
    if (half < m)
      out.emplace_back(fmt::format("fig{}_{}_last.svg", g.figure + 1, g.what),
                       array_signal_figure(sc, view, g.signal, half, m, g.what, g.unit, g.figure + 1, options, g.guard));
  }

  {  // Fig. 9: x against x_m for the first run.
    const Run& first = runs.front();
    const TimeSeries& ts = first.result->series;
    for (int i = 0; i < n; ++i) {
      PlotSpec spec;
      spec.title = fmt::format("Fig. 9: state x{} and reference x_m{} ({}{})", i + 1, i + 1,
                               total == 1 ? sc.name : first.name, total == 1 ? "" : ", " + sc.name);
      spec.x_label = "t [s]";
      spec.y_label = fmt::format("x{} [{}]", i + 1, sc.state_units);
      PlotSeries ref;
      ref.x = to_std(ts.t);
      ref.y = column(ts.xm, i);
      ref.label = fmt::format("x_m{} (reference)", i + 1);
      ref.color = 5;
      ref.style = LineStyle::Dashed;
      ref.width = 1.4;
      PlotSeries act;
      act.x = ref.x;
      act.y = column(ts.x, i);
      act.label = fmt::format("x{} (actual)", i + 1);
      act.color = 2;
      if (diverged(first)) act.end_note = stop_note(first);
      spec.series.push_back(std::move(ref));
      spec.series.push_back(std::move(act));
      out.emplace_back(fmt::format("fig9_state_x{}.svg", i + 1), render_svg(spec));
    }
  }
  return out;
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

std::string sja_curve_figure(const Scenario& sc, int array) {
  const double th1 = sc.theta_hat.theta1(array), th2 = sc.theta_hat.theta2(array);
  const double d_minus = sc.uncertainty.theta1.minus(array), d_plus = sc.uncertainty.theta1.plus(array);
  // v from where u = −θ2 (twice the deflection range below zero) to the guard's largest v.
  const double v_min = th1 / (2.0 * th2);
  const double v_max = th1 / sc.controller.epsilon_sat;
  PlotSpec spec;
  spec.title = fmt::format("Fig. 2: SJA curve u = \u03b82 - \u03b81/v, array {} ({})", array + 1, sc.name);
  spec.x_label = "v [V^2]";
  spec.y_label = "u [deg]";
  const double factors[] = {1.0, 1.0 - d_minus, 1.0 + d_plus, 1.0 - 0.5 * d_minus};
  const LineStyle styles[] = {LineStyle::Solid, LineStyle::Dashed, LineStyle::LongDashed, LineStyle::Dotted};
  for (std::size_t f = 0; f < 4; ++f) {
    const double factor = factors[f];
    PlotSeries s;
    s.label = factor == 1.0 ? fmt::format("nominal \u03b81 = {:.4g}", th1) : fmt::format("\u03b81 x {:.3f}", factor);
    s.style = styles[f];
    s.width = factor == 1.0 ? 1.8 : 1.2;
    constexpr int kPoints = 400;
    for (int k = 0; k < kPoints; ++k) {
      const double v = v_min + (v_max - v_min) * k / (kPoints - 1);
      s.x.push_back(v);
      s.y.push_back(sja_deflection(th1 * factor, th2, v));
    }
    spec.series.push_back(std::move(s));
  }
  spec.notes.push_back(fmt::format("v ends at the guard limit \u03b8\u03021/\u03b5_sat = {:.4g} (6)", v_max));
  return render_svg(spec);
}

std::string gust_figure(const Scenario& sc, double horizon) {
  PlotSpec spec;
  spec.title = fmt::format("Fig. 3: vertical gust velocity, FAR 1-cosine (U_ds = {:g} m/s, H = {:g} m, V0 = {:g} m/s)",
                           sc.gust.U_ds, sc.gust.H, sc.gust.V0);
  spec.x_label = "t [s]";
  spec.y_label = "gust velocity [m/s]";
  PlotSeries s;
  const double t_end = std::min(horizon, sc.gust.onset + 2.0 * gust_duration(sc.gust));
  constexpr int kPoints = 600;
  for (int k = 0; k < kPoints; ++k) {
    const double t = t_end * k / (kPoints - 1);
    s.x.push_back(t);
    // φ(t) = (1/V0)(U_ds/2)(1 − cos) is the velocity divided by V0.
    s.y.push_back(gust_profile(sc.gust, t).value * sc.gust.V0);
  }
  spec.series.push_back(std::move(s));
  return render_svg(spec);
}

Figures simulation_figures(const Scenario& sc, const SimulationResult& result) {
  StudyView view;
  view.runs = {{&result, sc.name}};
  view.total = 1;
  view.diverged_total = result.status != SimulationStatus::Completed ? 1 : 0;
  return figures_for(sc, result.settings.horizon, view, {});
}

MonteCarloBands MonteCarloFigureStream::bands(int id) const {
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
