#include "reports/plot.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <mutex>

#include <plplot/plplot.h>

namespace sjacert {

namespace {

std::mutex& plplot_mutex() {
  static std::mutex m;  // PLplot keeps its state in globals
  return m;
}

// cmap0: 0 background (white), 1 foreground (black), then a qualitative palette.
constexpr int kPalette[][3] = {{255, 255, 255}, {0, 0, 0},       {31, 119, 180}, {255, 127, 14},
                               {44, 160, 44},   {214, 39, 40},   {148, 103, 189}, {140, 86, 75},
                               {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207},
                               {0, 0, 128},     {128, 0, 0},     {0, 128, 0},    {90, 90, 90}};
constexpr int kColors = sizeof(kPalette) / sizeof(kPalette[0]);

double transform(double v, bool log_scale) {
  return log_scale ? (v > 0.0 ? std::log10(v) : std::numeric_limits<double>::quiet_NaN()) : v;
}

}  // namespace

std::string render_svg(const PlotSpec& spec) {
  std::lock_guard<std::mutex> lock(plplot_mutex());

  // Data range over finite points.
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (const PlotSeries& s : spec.series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      const double x = transform(s.x[i], spec.log_x), y = transform(s.y[i], spec.log_y);
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      xmin = std::min(xmin, x); xmax = std::max(xmax, x);
      ymin = std::min(ymin, y); ymax = std::max(ymax, y);
    }
  for (const PlotMarker& mk : spec.markers) {
    const double x = transform(mk.x, spec.log_x);
    if (!std::isfinite(x)) continue;
    xmin = std::min(xmin, x); xmax = std::max(xmax, x);
  }
  if (!std::isfinite(xmin)) { xmin = 0.0; xmax = 1.0; }
  if (!std::isfinite(ymin)) { ymin = 0.0; ymax = 1.0; }
  if (xmax <= xmin) { xmin -= 0.5; xmax += 0.5; }
  if (ymax <= ymin) { const double d = std::max(1e-12, std::abs(ymin) * 0.1); ymin -= d; ymax += d; }
  const double pad = 0.05 * (ymax - ymin);
  ymin -= pad; ymax += pad;

  char* buffer = nullptr;
  std::size_t size = 0;
  FILE* mem = open_memstream(&buffer, &size);
  if (!mem) return {};

  PLINT stream = 0;
  plmkstrm(&stream);
  plsdev("svg");
  plsfile(mem);
  plspage(0, 0, spec.width, spec.height, 0, 0);
  int r[kColors], g[kColors], b[kColors];
  for (int i = 0; i < kColors; ++i) { r[i] = kPalette[i][0]; g[i] = kPalette[i][1]; b[i] = kPalette[i][2]; }
  plscmap0(r, g, b, kColors);
  plinit();
  pladv(0);
  plvpor(0.10, 0.95, 0.12, 0.90);
  plwind(xmin, xmax, ymin, ymax);
  plcol0(1);
  plschr(0.0, 0.85);
  plbox(spec.log_x ? "bcnstl" : "bcnst", 0.0, 0, spec.log_y ? "bcnstlv" : "bcnstv", 0.0, 0);
  pllab(spec.x_label.c_str(), spec.y_label.c_str(), spec.title.c_str());

  int index = 0;
  for (const PlotSeries& s : spec.series) {
    const int color = s.color > 0 ? s.color : 2 + (index % (kColors - 3));
    ++index;
    plcol0(color);
    pllsty(s.dashed ? 2 : 1);
    // Draw finite runs only (a NaN or a non-positive value on a log axis breaks the line).
    std::vector<double> xs, ys;
    auto flush = [&] {
      if (xs.empty()) return;
      if (s.points) plpoin(static_cast<PLINT>(xs.size()), xs.data(), ys.data(), 17);
      else if (xs.size() > 1) plline(static_cast<PLINT>(xs.size()), xs.data(), ys.data());
      else plpoin(1, xs.data(), ys.data(), 17);
      xs.clear(); ys.clear();
    };
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      const double x = transform(s.x[i], spec.log_x), y = transform(s.y[i], spec.log_y);
      if (std::isfinite(x) && std::isfinite(y)) { xs.push_back(x); ys.push_back(y); }
      else flush();
    }
    flush();
  }
  pllsty(1);
  for (const PlotMarker& mk : spec.markers) {
    const double x = transform(mk.x, spec.log_x);
    if (!std::isfinite(x)) continue;
    plcol0(15);
    pllsty(3);
    const double xs[2] = {x, x}, ys[2] = {ymin, ymax};
    plline(2, xs, ys);
    pllsty(1);
    plschr(0.0, 0.7);
    plptex(x, ymax - 0.04 * (ymax - ymin), 0.0, 1.0, 1.05, mk.label.c_str());
    plschr(0.0, 0.85);
  }

  // Legend in normalized coordinates of the viewport, top right.
  std::vector<const PlotSeries*> labelled;
  for (const PlotSeries& s : spec.series) if (!s.label.empty()) labelled.push_back(&s);
  if (!labelled.empty()) {
    plwind(0.0, 1.0, 0.0, 1.0);
    plschr(0.0, 0.7);
    const double row = 0.045;
    const double top = spec.legend_bottom ? 0.03 + row * labelled.size() : 0.97;
    plcol0(0);
    const double bx[5] = {0.64, 0.995, 0.995, 0.64, 0.64};
    const double by[5] = {top + 0.02, top + 0.02, top - row * labelled.size() - 0.005,
                          top - row * labelled.size() - 0.005, top + 0.02};
    plfill(4, bx, by);
    plcol0(1);
    plline(5, bx, by);
    for (std::size_t k = 0; k < labelled.size(); ++k) {
      const PlotSeries& s = *labelled[k];
      std::size_t pos = 0;
      for (const PlotSeries& t : spec.series) { if (&t == &s) break; ++pos; }
      const int color = s.color > 0 ? s.color : 2 + static_cast<int>(pos % (kColors - 3));
      const double y = top - row * (static_cast<double>(k) + 0.5);
      plcol0(color);
      pllsty(s.dashed ? 2 : 1);
      const double lx[2] = {0.65, 0.71}, ly[2] = {y, y};
      if (s.points) plpoin(1, &lx[0], &ly[0], 17); else plline(2, lx, ly);
      pllsty(1);
      plcol0(1);
      plptex(0.72, y, 1.0, 0.0, 0.0, s.label.c_str());
    }
  }
  plend1();  // closes `mem` (PLplot fcloses its output file), which finalizes buffer and size
  std::string svg(buffer, size);
  std::free(buffer);
  return svg;
}

}  // namespace sjacert
