#include "reports/simulation_figures.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "model/gust.hpp"
#include "model/sja_actuator.hpp"
#include "reports/plot.hpp"

namespace sjacert {

namespace {

std::vector<double> column(const Eigen::MatrixXd& M, Eigen::Index j) {
  std::vector<double> v(static_cast<std::size_t>(M.rows()));
  for (Eigen::Index k = 0; k < M.rows(); ++k) v[static_cast<std::size_t>(k)] = M(k, j);
  return v;
}

std::vector<double> to_std(const Eigen::VectorXd& x) { return {x.data(), x.data() + x.size()}; }

std::vector<double> row_norms(const Eigen::MatrixXd& M) {
  std::vector<double> v(static_cast<std::size_t>(M.rows()));
  for (Eigen::Index k = 0; k < M.rows(); ++k) v[static_cast<std::size_t>(k)] = M.row(k).norm();
  return v;
}

/// The simulations to draw (one for `simulate`, all cases for `montecarlo`).
struct Run {
  const SimulationResult* result;
  std::string name;
};

std::string subtitle(const Scenario& sc, std::size_t runs) {
  return runs == 1 ? sc.name : fmt::format("{}, {} cases", sc.name, runs);
}

/// One figure of a signal (u or v) for arrays [first, last), every run overlaid.
std::string array_signal_figure(const Scenario& sc, const std::vector<Run>& runs,
                                const Eigen::MatrixXd TimeSeries::*signal, int first, int last,
                                const std::string& what, const std::string& unit, int figure) {
  PlotSpec spec;
  spec.title = fmt::format("Fig. {}: {} of arrays {}-{} ({})", figure, what, first + 1, last,
                           subtitle(sc, runs.size()));
  spec.x_label = "t [s]";
  spec.y_label = fmt::format("{} [{}]", what, unit);
  for (int j = first; j < last; ++j) {
    bool first_run = true;
    for (const Run& run : runs) {
      const TimeSeries& ts = run.result->series;
      PlotSeries s;
      s.x = to_std(ts.t);
      s.y = column(ts.*signal, j);
      s.color = 2 + (j - first);
      if (first_run) s.label = fmt::format("array {}", j + 1);
      first_run = false;
      spec.series.push_back(std::move(s));
    }
  }
  return render_svg(spec);
}

Figures figures_for(const Scenario& sc, double horizon, const std::vector<Run>& runs) {
  Figures out;
  out.emplace_back("fig2_sja_curve.svg", sja_curve_figure(sc));
  if (sc.gust.enabled) out.emplace_back("fig3_gust.svg", gust_figure(sc, horizon));
  if (runs.empty()) return out;
  const int n = sc.n(), m = sc.m();

  {  // Fig. 4: tracking error norm of every run (log scale) and each component.
    PlotSpec spec;
    spec.title = fmt::format("Fig. 4: tracking error ||e|| ({})", subtitle(sc, runs.size()));
    spec.x_label = "t [s]";
    spec.y_label = fmt::format("||e|| [{}]", sc.state_units);
    spec.log_y = true;
    for (const Run& run : runs) {
      PlotSeries s;
      s.x = to_std(run.result->series.t);
      s.y = row_norms(run.result->series.e);
      s.color = 3;
      spec.series.push_back(std::move(s));
    }
    out.emplace_back("fig4_error_norm.svg", render_svg(spec));
    for (int i = 0; i < n; ++i) {
      PlotSpec c;
      c.title = fmt::format("Fig. 4: tracking error e{} ({})", i + 1, subtitle(sc, runs.size()));
      c.x_label = "t [s]";
      c.y_label = fmt::format("e{} [{}]", i + 1, sc.state_units);
      for (const Run& run : runs) {
        PlotSeries s;
        s.x = to_std(run.result->series.t);
        s.y = column(run.result->series.e, i);
        s.color = 2;
        c.series.push_back(std::move(s));
      }
      out.emplace_back(fmt::format("fig4_error_e{}.svg", i + 1), render_svg(c));
    }
  }
  // Figs. 5-6 (u) and 7-8 (v): the first half of the arrays, then the rest.
  const int half = (m + 1) / 2;
  out.emplace_back("fig5_u_first.svg", array_signal_figure(sc, runs, &TimeSeries::u, 0, half, "u", "deg", 5));
  if (half < m)
    out.emplace_back("fig6_u_last.svg", array_signal_figure(sc, runs, &TimeSeries::u, half, m, "u", "deg", 6));
  out.emplace_back("fig7_v_first.svg", array_signal_figure(sc, runs, &TimeSeries::v, 0, half, "v", "V^2", 7));
  if (half < m)
    out.emplace_back("fig8_v_last.svg", array_signal_figure(sc, runs, &TimeSeries::v, half, m, "v", "V^2", 8));

  {  // Fig. 9: x against x_m for the first run.
    const TimeSeries& ts = runs.front().result->series;
    for (int i = 0; i < n; ++i) {
      PlotSpec spec;
      spec.title = fmt::format("Fig. 9: state x{} and reference x_m{} ({})", i + 1, i + 1, runs.front().name);
      spec.x_label = "t [s]";
      spec.y_label = fmt::format("x{} [{}]", i + 1, sc.state_units);
      PlotSeries ref{to_std(ts.t), column(ts.xm, i), fmt::format("x_m{} (reference)", i + 1), 5, true};
      PlotSeries act{to_std(ts.t), column(ts.x, i), fmt::format("x{} (actual)", i + 1), 2, false};
      spec.series.push_back(std::move(ref));
      spec.series.push_back(std::move(act));
      out.emplace_back(fmt::format("fig9_state_x{}.svg", i + 1), render_svg(spec));
    }
  }
  return out;
}

}  // namespace

std::string sja_curve_figure(const Scenario& sc, int array) {
  const double th1 = sc.theta_hat.theta1(array), th2 = sc.theta_hat.theta2(array);
  const double d_minus = sc.uncertainty.theta1.minus(array), d_plus = sc.uncertainty.theta1.plus(array);
  // v from where u = −θ2 (twice the deflection range below zero) to the guard's largest v.
  const double v_min = th1 / (2.0 * th2);
  const double v_max = th1 / sc.controller.epsilon_sat;
  PlotSpec spec;
  spec.title = fmt::format("Fig. 2: SJA curve u = theta2 - theta1/v, array {} ({})", array + 1, sc.name);
  spec.x_label = "v [V^2]";
  spec.y_label = "u [deg]";
  spec.legend_bottom = true;
  const double factors[] = {1.0, 1.0 - d_minus, 1.0 + d_plus, 1.0 - 0.5 * d_minus};
  for (double factor : factors) {
    PlotSeries s;
    s.label = factor == 1.0 ? fmt::format("nominal theta1 = {:.4g}", th1)
                            : fmt::format("theta1 x {:.3f}", factor);
    s.dashed = factor != 1.0;
    constexpr int kPoints = 400;
    for (int k = 0; k < kPoints; ++k) {
      const double v = v_min + (v_max - v_min) * k / (kPoints - 1);
      s.x.push_back(v);
      s.y.push_back(sja_deflection(th1 * factor, th2, v));
    }
    spec.series.push_back(std::move(s));
  }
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
  return figures_for(sc, result.settings.horizon, {{&result, sc.name}});
}

Figures monte_carlo_figures(const Scenario& sc, const MonteCarloResult& r) {
  std::vector<Run> runs;
  for (const MonteCarloCase& c : r.cases)
    if (c.simulation.series.samples() > 0)
      runs.push_back({&c.simulation, fmt::format("{}, case {} (max deviation {:.1f} %)", sc.name, c.index,
                                                 100.0 * c.max_relative_deviation)});
  return figures_for(sc, r.simulation.horizon, runs);
}

}  // namespace sjacert
