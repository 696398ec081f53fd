// Polyline decimation for the SVG figures (reports/plot.hpp).
#include "reports/plot.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace sjacert {

namespace {

/// Perpendicular distance of (px, py) from the segment a–b.
double segment_distance(double px, double py, double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0.0 ? ((px - ax) * dx + (py - ay) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(px - (ax + t * dx), py - (ay + t * dy));
}

/// Ramer–Douglas–Peucker on indices idx[first..last] of (x, y); appends kept indices (without
/// the last) to `out`.
void rdp(const std::vector<double>& x, const std::vector<double>& y, const std::vector<std::size_t>& idx,
         double tolerance, std::vector<std::size_t>& out) {
  if (idx.empty()) return;
  std::vector<char> keep(idx.size(), 0);
  keep.front() = keep.back() = 1;
  std::vector<std::pair<std::size_t, std::size_t>> stack{{0, idx.size() - 1}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (b <= a + 1) continue;
    double worst = -1.0;
    std::size_t at = a;
    for (std::size_t k = a + 1; k < b; ++k) {
      const double d = segment_distance(x[idx[k]], y[idx[k]], x[idx[a]], y[idx[a]], x[idx[b]], y[idx[b]]);
      if (d > worst) { worst = d; at = k; }
    }
    if (worst > tolerance) {
      keep[at] = 1;
      stack.emplace_back(a, at);
      stack.emplace_back(at, b);
    }
  }
  for (std::size_t k = 0; k < idx.size(); ++k)
    if (keep[k]) out.push_back(idx[k]);
}

/// A run of finite points reduced to first, min, max, last per pixel column, in index order.
std::vector<std::size_t> column_extremes(const std::vector<double>& x, const std::vector<double>& y,
                                         const std::vector<std::size_t>& run) {
  std::vector<std::size_t> out;
  std::size_t k = 0;
  while (k < run.size()) {
    const double column = std::floor(x[run[k]]);
    std::size_t first = run[k], last = run[k], lo = run[k], hi = run[k];
    while (k < run.size() && std::floor(x[run[k]]) == column) {
      const std::size_t i = run[k];
      last = i;
      if (y[i] < y[lo]) lo = i;
      if (y[i] > y[hi]) hi = i;
      ++k;
    }
    std::size_t pick[4] = {first, lo, hi, last};
    std::sort(pick, pick + 4);
    for (std::size_t j = 0; j < 4; ++j)
      if (out.empty() || out.back() != pick[j]) out.push_back(pick[j]);
  }
  return out;
}

}  // namespace

std::vector<std::size_t> decimate_polyline(const std::vector<double>& x, const std::vector<double>& y,
                                           double tolerance, std::size_t max_points) {
  std::vector<std::size_t> out;
  const std::size_t n = std::min(x.size(), y.size());
  std::vector<std::size_t> run;
  auto flush = [&] {
    if (run.empty()) return;
    if (run.size() > max_points) run = column_extremes(x, y, run);
    rdp(x, y, run, tolerance, out);
    run.clear();
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(x[i]) && std::isfinite(y[i])) {
      run.push_back(i);
    } else {
      flush();
      out.push_back(i);  // the break
    }
  }
  flush();
  return out;
}

}  // namespace sjacert
