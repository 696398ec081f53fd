#pragma once
/// Line plots rendered to SVG with PLplot (svg device), returned as text so the caller
/// decides where (and whether) to write them.

#include <string>
#include <vector>

namespace sjacert {

struct PlotSeries {
  std::vector<double> x, y;
  std::string label;     ///< legend entry; empty for none
  int color = -1;        ///< PLplot cmap0 index (1..15); -1 picks one by position
  bool dashed = false;
  bool points = false;   ///< markers instead of a line
};

/// A vertical marker line at x, e.g. p* or the preset's box.
struct PlotMarker {
  double x = 0.0;
  std::string label;
};

struct PlotSpec {
  std::string title;
  std::string x_label;  ///< with units, e.g. "t [s]"
  std::string y_label;
  std::vector<PlotSeries> series;
  std::vector<PlotMarker> markers;
  bool log_x = false;  ///< log10 x axis (non-positive x values are not drawn)
  bool log_y = false;
  bool legend_bottom = false;  ///< legend in the lower right corner instead of the upper right
  int width = 900, height = 600;  ///< pixels
};

/// Renders one plot.  Thread-safe (PLplot state is guarded internally).
std::string render_svg(const PlotSpec& spec);

}  // namespace sjacert
