#pragma once
/// SVG figures of simulations in the layout of the paper's Figures 2–9.
///
/// A study of up to MonteCarloFigureOptions::trace_limit cases draws every trace, as the paper
/// does; a larger one draws, per signal, the median, the 5–95 % band and the min–max band of
/// the cases that completed, plus the cases with the largest transient and the first diverged
/// cases (up to a few) on top, so that a figure stays small and readable for any number of cases.
/// The bands are built case by case (MonteCarloFigureStream) in memory that does not grow with
/// the number of cases: min and max over every completed case; the 5 %, median and 95 % curves
/// over all of them up to quantile_sample completed cases, and above that over a uniform sample
/// of quantile_sample of them (chosen by a hash of the case index, so the same for any thread or
/// process count), which the figure's note and the band table's header say.
/// A diverged trace ends with a note "case k diverged at t = …"; the voltage figures mark the
/// guard limit θ̂1_i/ε_sat of each array (the largest v the guard (6) lets through).

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "analysis/simulation/monte_carlo.hpp"
#include "analysis/simulation/simulation.hpp"
#include "model/scenario.hpp"

namespace sjacert {

/// (file name, SVG text) pairs.
using Figures = std::vector<std::pair<std::string, std::string>>;

struct MonteCarloFigureOptions {
  /// Up to this many cases every trace is drawn; above it, percentile bands.  A few dozen
  /// traces are what a reader can still tell apart.
  std::int64_t trace_limit = 40;
  int worst_cases = 3;      ///< band mode: the cases with the largest transient max ||e|| drawn on top
  int diverged_notes = 4;   ///< diverged traces drawn (band mode) or annotated (trace mode)
  /// The 5 %, median and 95 % curves are over at most this many completed cases (a sampled
  /// estimate above it; min and max are always over every case) ...
  std::int64_t quantile_sample = 1000;
  /// ... and over no more than fit in these bytes (8 per value of each band signal and recorded
  /// time), but never fewer than 100 cases.
  double quantile_sample_bytes = 64.0 * 1024.0 * 1024.0;

  /// Refuses a negative count, a quantile sample below one case, or a byte budget that is not
  /// a positive finite number (InputError naming the field).
  void validate() const;
};

/// Per recorded time, over the completed cases of a study: min, max and the 5 %, 50 % and 95 %
/// quantiles (linear interpolation between order statistics).
struct MonteCarloBands {
  std::vector<double> t, min, p05, median, p95, max;
  std::size_t runs = 0;  ///< the completed cases
};

/// The figures and the band table of a Monte Carlo study, built from its cases one at a time
/// (MonteCarloOptions::series_sink): it keeps every case's series only up to trace_limit cases,
/// then only the first case, the worst_cases largest transients and the first diverged_notes
/// stopped runs, beside per-time min and max and a sample of at most quantile_sample cases for
/// the quantiles.  The result does not depend on the order of add() calls.
class MonteCarloFigureStream {
 public:
  explicit MonteCarloFigureStream(const Scenario& scenario, MonteCarloFigureOptions options = {});
  ~MonteCarloFigureStream();
  MonteCarloFigureStream(const MonteCarloFigureStream&) = delete;
  MonteCarloFigureStream& operator=(const MonteCarloFigureStream&) = delete;

  /// One case with its recorded series (a case without one is not drawn).
  void add(const MonteCarloCase& c);
  /// The cases of a slice, their statistics over `threads` threads (0: every hardware thread);
  /// the same result as adding them one at a time.
  void add(std::span<const MonteCarloCase> cases, int threads = 0);
  /// The cases added with a series.
  std::int64_t cases() const;
  /// The completed cases the quantile curves are over (all completed ones up to quantile_sample).
  std::int64_t quantile_cases() const;
  /// The bytes held now (series, per-time statistics, the quantile sample).
  double bytes() const;

  /// Figs. 2–9 as monte_carlo_figures draws them; `horizon` for the gust figure.
  Figures figures(double horizon) const;
  /// The table monte_carlo_bands_csv writes.
  std::string bands_csv() const;

 private:
  struct State;
  /// The bands of one signal (every signal's computed at the first call after the last add()).
  MonteCarloBands bands(int signal) const;
  MonteCarloBands compute_bands(int signal) const;
  std::unique_ptr<State> state_;
};

/// Fig. 2: the SJA curve u(v) of array `array` for the nominal θ1 and θ1·(1 ± d) where d is
/// the scenario's θ1 deviation bound.
std::string sja_curve_figure(const Scenario& scenario, int array = 0);

/// Fig. 3: the vertical gust velocity (U_ds/2)(1 − cos(π s/H)) over time.
std::string gust_figure(const Scenario& scenario, double horizon);

/// Figs. 2–9 for one simulation.
Figures simulation_figures(const Scenario& scenario, const SimulationResult& result);

/// Figs. 2–9 for a Monte Carlo study (cases with a recorded series): every trace or bands
/// (see the file comment) in Figs. 4–8, case 0 in Fig. 9.
Figures monte_carlo_figures(const Scenario& scenario, const MonteCarloResult& result,
                            const MonteCarloFigureOptions& options = {});

/// The data of the band figures: one row per recorded time, for ||e||, each e_i, u_j and v_j the
/// min, 5 %, median, 95 % and max over the completed cases (linear interpolation between
/// order statistics; the quantiles over a sample above quantile_sample completed cases, said
/// in a first line "# ...").  Empty when no case has a recorded series.
std::string monte_carlo_bands_csv(const Scenario& scenario, const MonteCarloResult& result,
                                  const MonteCarloFigureOptions& options = {});

}  // namespace sjacert
