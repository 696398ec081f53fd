#pragma once
/// The drawn study shared by the single-run and Monte Carlo figures (simulation_figures.cpp,
/// monte_carlo_figures.cpp): the runs whose traces appear, the ids of the signals, and the bands
/// and ranges of a study too large to draw trace by trace.  Internal to reports/.

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <fmt/format.h>

#include "analysis/simulation/simulation.hpp"
#include "model/scenario.hpp"
#include "reports/simulation_figures.hpp"

namespace sjacert::figure_views {

struct Run {
  const SimulationResult* result;
  std::string name;     ///< "case 7" (or the scenario name for a single run)
};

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

/// Figures 2–9 of the study `view` over [0, horizon].
Figures figures_for(const Scenario& sc, double horizon, const StudyView& view, const MonteCarloFigureOptions& options);

}  // namespace sjacert::figure_views
