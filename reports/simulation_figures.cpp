/// The figures of one study: Figures 2–9 drawn from a StudyView, and the single-run figures.
#include "reports/simulation_figures.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include <fmt/format.h>

#include "model/gust.hpp"
#include "model/sja_actuator.hpp"
#include "reports/figure_views.hpp"
#include "reports/plot.hpp"

namespace sjacert {

using namespace figure_views;

namespace {

std::vector<double> column(const Eigen::MatrixXd& M, Eigen::Index j) {
  std::vector<double> v(static_cast<std::size_t>(M.rows()));
  for (Eigen::Index k = 0; k < M.rows(); ++k) v[static_cast<std::size_t>(k)] = M(k, j);
  return v;
}

std::vector<double> to_std(const Eigen::VectorXd& x) { return {x.data(), x.data() + x.size()}; }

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

}  // namespace

namespace figure_views {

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

}  // namespace figure_views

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

}  // namespace sjacert
