// Marker labels above a figure's frame (reports/plot_labels.hpp).
#include "reports/plot_labels.hpp"

#include <algorithm>
#include <limits>

namespace sjacert::plot_layout {

int place_marker_labels(std::vector<MarkerLabel>& labels, double frame_left, double strip_right) {
  std::sort(labels.begin(), labels.end(), [](const MarkerLabel& a, const MarkerLabel& b) { return a.x_px > b.x_px; });
  const std::size_t k_labels = labels.size();
  std::vector<std::vector<bool>> sides(k_labels);
  for (std::size_t i = 0; i < k_labels; ++i) {
    const MarkerLabel& ml = labels[i];
    if (ml.x_px + 6.0 + ml.w <= strip_right) sides[i].push_back(false);
    if (ml.x_px - 6.0 - ml.w >= 4.0) sides[i].push_back(true);
    if (sides[i].empty()) sides[i].push_back(ml.x_px - frame_left > strip_right - ml.x_px);  // too long: the wider side
  }
  auto place = [&](std::size_t i, bool left, int row) {
    MarkerLabel& ml = labels[i];
    ml.left = left;
    ml.x0 = left ? ml.x_px - 6.0 - ml.w : ml.x_px;
    ml.x1 = left ? ml.x_px : ml.x_px + 6.0 + ml.w;
    ml.row = row;
  };
  // Whether label i (placed) clashes with none of labels 0..i-1.
  auto fits = [&](std::size_t i, bool lines) {
    const MarkerLabel& ml = labels[i];
    for (std::size_t q = 0; q < i; ++q) {
      const MarkerLabel& p = labels[q];
      if (p.row == ml.row && p.x1 + 8.0 > ml.x0 && ml.x1 + 8.0 > p.x0) return false;  // one row: apart
      if (!lines) continue;
      if (p.row > ml.row && p.x_px > ml.x0 - 4.0 && p.x_px < ml.x1 + 4.0) return false;  // p's line crosses ml
      if (p.row < ml.row && ml.x_px > p.x0 - 4.0 && ml.x_px < p.x1 + 4.0) return false;  // ml's line crosses p
    }
    return true;
  };
  std::vector<MarkerLabel> best;
  int rows = std::numeric_limits<int>::max();
  long nodes = 0;
  auto search = [&](auto&& self, std::size_t i, int used) -> void {
    if (++nodes > 100000 || used >= rows) return;
    if (i == k_labels) {
      rows = used;
      best = labels;
      return;
    }
    // Any row below the best count so far (a row left empty for now may be filled by a later
    // label; rows that stay empty are removed below without changing any relation).
    for (int r = 0; r < static_cast<int>(k_labels) && r + 1 < rows; ++r)
      for (const bool left : sides[i]) {
        place(i, left, r);
        if (fits(i, true)) self(self, i + 1, std::max(used, r + 1));
      }
  };
  if (k_labels > 0) search(search, 0, 0);
  if (rows != std::numeric_limits<int>::max()) {
    labels = best;
    std::vector<int> used_rows;
    for (const MarkerLabel& ml : labels) used_rows.push_back(ml.row);
    std::sort(used_rows.begin(), used_rows.end());
    used_rows.erase(std::unique(used_rows.begin(), used_rows.end()), used_rows.end());
    for (MarkerLabel& ml : labels)
      ml.row = static_cast<int>(std::lower_bound(used_rows.begin(), used_rows.end(), ml.row) - used_rows.begin());
    rows = static_cast<int>(used_rows.size());
  } else {
    rows = 0;
    for (std::size_t i = 0; i < k_labels; ++i) {
      int row = 0;
      for (place(i, sides[i].front(), row); !fits(i, false);) place(i, sides[i].front(), ++row);
      rows = std::max(rows, row + 1);
    }
  }
  if (k_labels == 0) rows = 0;
  return rows;
}

}  // namespace sjacert::plot_layout
