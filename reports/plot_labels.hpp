#pragma once
/// Internal to reports/ (not installed): the placement of marker labels in the strip above a
/// figure's frame (reports/plot.hpp).
#include <vector>

#include "reports/plot.hpp"

namespace sjacert::plot_layout {

/// A marker's label: its line at x_px and its width w (page pixels) in; its extent [x0, x1],
/// side and row (0 = the lowest) out.
struct MarkerLabel {
  double x_px, w, x0 = 0.0, x1 = 0.0;
  bool left = false;
  int row = 0;
  const PlotMarker* m;
};

/// Places `labels` in rows of the strip that ends at strip_right pixels above a frame whose
/// left edge is at frame_left, and returns the number of rows used.  Rows are counted bottom
/// up.  A marker's line rises from the frame to its label's row, so besides keeping labels of
/// one row apart, a label must not lie across the line of a marker whose label is in a higher
/// row.  Each label goes right or left of its line (where the strip has room); the rows and
/// sides are found by a depth-first search for the fewest rows with no label crossed by a line
/// (markers are few; the search is capped), and where none exists, greedily with labels merely
/// kept apart.  `labels` comes back sorted by x_px, right to left.
int place_marker_labels(std::vector<MarkerLabel>& labels, double frame_left, double strip_right);

}  // namespace sjacert::plot_layout
