#pragma once
/// Line plots rendered to SVG with PLplot (svg device), returned as text so the caller
/// decides where (and whether) to write them.
///
/// Layout, so that a figure can go on a slide as it is: the legend sits outside the data (in a
/// column right of the plot, or below it with legend_bottom), the labels of vertical markers
/// sit in a strip above the plot beside their line (never drawn along it), notes go below the
/// axis label, every axis has labelled ticks (a log axis spanning less than a decade gets
/// labelled ticks in its own units), and curves that coincide are drawn in distinct line
/// styles with a note saying so.  Series are decimated to what the figure can show (see
/// decimate_polyline), so a figure stays small whatever the length of the data.

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace sjacert {

enum class LineStyle { Solid, Dashed, LongDashed, Dotted };

struct PlotSeries {
  std::vector<double> x, y;
  std::string label;     ///< legend entry; empty for none
  int color = -1;        ///< PLplot cmap0 index (1..15); -1 picks one by position
  bool dashed = false;   ///< the same as style = Dashed (kept for existing callers)
  bool points = false;   ///< markers instead of a line
  LineStyle style = LineStyle::Solid;
  double width = 1.0;    ///< line width (PLplot units, 1 = thin)
  /// Text written beside the last point drawn (inside the displayed range), with a cross on
  /// that point: e.g. "case 7 diverged at t = 3.2 s".
  std::string end_note;
};

/// A vertical marker line at x, e.g. p* or the preset's box; its label goes above the plot.
struct PlotMarker {
  double x = 0.0;
  std::string label;
};

/// A horizontal reference line at y, e.g. the guard limit θ̂1/ε_sat of a voltage.
struct PlotLevel {
  double y = 0.0;
  std::string label;
  int color = -1;  ///< -1: grey
};

/// A shaded band between two curves on a common x grid (e.g. the 5–95 % range of many runs).
struct PlotBand {
  std::vector<double> x, lower, upper;
  std::string label;     ///< legend entry; empty for none
  int color = 2;         ///< cmap0 index of the hue
  double opacity = 0.25; ///< fill opacity
};

struct PlotSpec {
  std::string title;
  std::string x_label;  ///< with units, e.g. "t [s]"
  std::string y_label;
  std::vector<PlotSeries> series;
  std::vector<PlotMarker> markers;
  std::vector<PlotLevel> levels;
  std::vector<PlotBand> bands;   ///< drawn first, under the series
  std::vector<std::string> notes;  ///< lines of text below the axis label
  bool log_x = false;  ///< log10 x axis (non-positive x values are not drawn)
  bool log_y = false;  ///< log10 y axis (non-positive y values are not drawn)
  bool legend_bottom = false;  ///< legend below the plot instead of in a column on its right
  /// Displayed y range in data units; by default the range of every series, band and level.
  /// Lines beyond it are clipped at the frame.
  std::optional<std::pair<double, double>> y_range;
  /// Displayed x range in data units (e.g. the whole grid of a sweep, where some series have no
  /// point at its ends); by default the range of every series, band and marker.
  std::optional<std::pair<double, double>> x_range;
  int width = 900, height = 600;  ///< pixels of the plot itself; legend and notes add to them
};

/// Renders one plot.  Thread-safe (PLplot state is guarded internally).
std::string render_svg(const PlotSpec& spec);

/// Indices of the points of the polyline (x_k, y_k), given in pixels, that keep it within
/// `tolerance` pixels of the original everywhere (Ramer–Douglas–Peucker on runs of finite
/// points; a run longer than `max_points` is first reduced to the first, lowest, highest and
/// last point of every pixel column).  The first and last point of each run are kept; a
/// non-finite point breaks the line and is kept as the break.
std::vector<std::size_t> decimate_polyline(const std::vector<double>& x, const std::vector<double>& y,
                                           double tolerance = 0.25, std::size_t max_points = 4096);

}  // namespace sjacert
