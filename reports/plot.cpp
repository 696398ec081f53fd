#include "reports/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <mutex>

#include <fmt/format.h>
#include <plplot/plplot.h>

#include "reports/plot_labels.hpp"

namespace sjacert {

namespace {

std::mutex& plplot_mutex() {
  static std::mutex m;  // PLplot keeps its state in globals
  return m;
}

// cmap0: 0 background (white), 1 foreground (black), then a qualitative palette; 16.. are
// scratch entries whose colour and opacity are set just before a fill.
constexpr int kPalette[][3] = {{255, 255, 255}, {0, 0, 0},       {31, 119, 180}, {255, 127, 14},
                               {44, 160, 44},   {214, 39, 40},   {148, 103, 189}, {140, 86, 75},
                               {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207},
                               {0, 0, 128},     {128, 0, 0},     {0, 128, 0},    {90, 90, 90}};
constexpr int kColors = sizeof(kPalette) / sizeof(kPalette[0]);
constexpr int kScratch = kColors;      // fill colour with opacity
constexpr int kWhiteBox = kColors + 1;  // translucent white behind text drawn over data

// Text geometry.  The page is set to 72 dots per inch (plspage), so 1 px = 25.4/72 mm, and the
// character height is set explicitly (plschr), so the layout below is in known pixels.  The
// advance of a character of the svg driver's sans-serif font is about 0.55 of its font size,
// and the font size is 4/3 of PLplot's character height.
constexpr double kMmPerPx = 25.4 / 72.0;
constexpr double kCharMm = 4.5;  // axis labels and ticks
constexpr double kCharPx = kCharMm / kMmPerPx;
constexpr double kSmall = 0.78;  // scale of legend, marker and note text
double text_width_px(const std::string& text, double scale) {
  std::size_t glyphs = 0;  // UTF-8 code points, combining marks included (a slight overestimate)
  for (unsigned char c : text) glyphs += (c & 0xC0) != 0x80;
  return static_cast<double>(glyphs) * 0.55 * (4.0 / 3.0) * kCharPx * scale;
}
constexpr double kRowPx = 1.9 * kCharPx * kSmall;  // one line of small text
constexpr double kInfinity = std::numeric_limits<double>::infinity();

double transform(double v, bool log_scale) {
  return log_scale ? (v > 0.0 ? std::log10(v) : std::numeric_limits<double>::quiet_NaN()) : v;
}

int series_color(const PlotSeries& s, std::size_t position) {
  return s.color > 0 ? s.color : 2 + static_cast<int>(position % (kColors - 3));
}

int pl_style(LineStyle s) {
  switch (s) {
    case LineStyle::Solid: return 1;
    case LineStyle::Dashed: return 2;
    case LineStyle::LongDashed: return 3;
    case LineStyle::Dotted: return 8;
  }
  return 1;
}

/// A "nice" step (1, 2 or 5 times a power of ten) near `raw`.
double nice_step(double raw) {
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / p;
  return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * p;
}

/// Tick values in data units for a log axis spanning [10^lo, 10^hi] with fewer than two
/// decades inside: linear nice ticks, so that the axis is labelled in its own units.
std::vector<double> small_log_ticks(double lo, double hi) {
  const double a = std::pow(10.0, lo), b = std::pow(10.0, hi);
  const double step = nice_step((b - a) / 4.0);
  std::vector<double> ticks;
  for (double v = std::ceil(a / step) * step; v <= b * (1.0 + 1e-12); v += step)
    if (v > 0.0) ticks.push_back(v);
  return ticks;
}

bool needs_small_log_ticks(double lo, double hi) { return std::floor(hi) - std::ceil(lo) < 1.0; }


struct Layout {
  double page_w = 0.0, page_h = 0.0;  // px
  double vx0 = 0.0, vx1 = 0.0, vy0 = 0.0, vy1 = 0.0;  // plot frame, px from bottom left
  double legend_x = 0.0, legend_top = 0.0;  // px
  double notes_top = 0.0;
  int marker_rows = 0;
};

/// Draws text at page pixel coordinates (the viewport must be the whole page, window in px).
void page_text(double x, double y, double just, const std::string& text, double scale) {
  plschr(kCharMm, scale);
  plptex(x, y, 1.0, 0.0, just, text.c_str());
}

void white_box(double x0, double y0, double x1, double y1) {
  plcol0(kWhiteBox);
  const double bx[4] = {x0, x1, x1, x0}, by[4] = {y0, y0, y1, y1};
  plfill(4, bx, by);
}

struct LegendEntry {
  std::string label;
  int color = 1;
  LineStyle style = LineStyle::Solid;
  double width = 1.0;
  bool points = false;
  bool band = false;
  double opacity = 1.0;
};

void set_fill(int color, double opacity) {
  const int c = std::clamp(color, 0, kColors - 1);
  plscol0a(kScratch, kPalette[c][0], kPalette[c][1], kPalette[c][2], opacity);
  plcol0(kScratch);
}

}  // namespace

std::string render_svg(const PlotSpec& spec) {
  std::lock_guard<std::mutex> lock(plplot_mutex());

  // ---- data range (transformed coordinates) ----
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  auto add_point = [&](double xv, double yv) {
    const double x = transform(xv, spec.log_x), y = transform(yv, spec.log_y);
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    xmin = std::min(xmin, x); xmax = std::max(xmax, x);
    ymin = std::min(ymin, y); ymax = std::max(ymax, y);
  };
  for (const PlotSeries& s : spec.series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) add_point(s.x[i], s.y[i]);
  for (const PlotBand& b : spec.bands)
    for (std::size_t i = 0; i < b.x.size() && i < b.lower.size() && i < b.upper.size(); ++i) {
      add_point(b.x[i], b.lower[i]);
      add_point(b.x[i], b.upper[i]);
    }
  for (const PlotMarker& mk : spec.markers) {
    const double x = transform(mk.x, spec.log_x);
    if (std::isfinite(x)) { xmin = std::min(xmin, x); xmax = std::max(xmax, x); }
  }
  for (const PlotLevel& l : spec.levels) {
    const double y = transform(l.y, spec.log_y);
    if (std::isfinite(y)) { ymin = std::min(ymin, y); ymax = std::max(ymax, y); }
  }
  if (spec.y_range) {
    const double lo = transform(spec.y_range->first, spec.log_y), hi = transform(spec.y_range->second, spec.log_y);
    if (std::isfinite(lo) && std::isfinite(hi) && hi > lo) { ymin = lo; ymax = hi; }
  }
  if (spec.x_range) {
    const double lo = transform(spec.x_range->first, spec.log_x), hi = transform(spec.x_range->second, spec.log_x);
    if (std::isfinite(lo) && std::isfinite(hi) && hi > lo) { xmin = std::min(xmin, lo); xmax = std::max(xmax, hi); }
  }
  if (!std::isfinite(xmin)) { xmin = 0.0; xmax = 1.0; }
  if (!std::isfinite(ymin)) { ymin = 0.0; ymax = 1.0; }
  if (xmax <= xmin) { const double d = std::max(1e-12, std::abs(xmin) * 0.1); xmin -= d; xmax += d; }
  if (ymax <= ymin) { const double d = std::max(1e-12, std::abs(ymin) * 0.1); ymin -= d; ymax += d; }
  if (!spec.y_range) {
    const double pad = 0.05 * (ymax - ymin);
    ymin -= pad; ymax += pad;
  }

  // ---- styles: curves that coincide get distinct styles and one short note per panel ----
  const std::size_t count = spec.series.size();
  std::vector<LineStyle> style(count);
  std::vector<double> width(count);
  for (std::size_t i = 0; i < count; ++i) {
    const PlotSeries& s = spec.series[i];
    style[i] = s.style != LineStyle::Solid ? s.style : (s.dashed ? LineStyle::Dashed : LineStyle::Solid);
    width[i] = s.width;
  }
  std::vector<std::string> notes;
  int coinciding = 0, overlapping = 0;  // whole curves on top of others; curves sharing a stretch
  {
    const double tol = 2e-3 * (ymax - ymin);  // about a pixel of the plot's height
    for (std::size_t j = 0; j < count; ++j) {
      const PlotSeries& b = spec.series[j];
      if (b.points || b.label.empty() || b.x.size() < 2) continue;
      std::vector<LineStyle> taken;
      for (std::size_t i = 0; i < j; ++i) {
        const PlotSeries& a = spec.series[i];
        if (a.points || a.label.empty() || a.x.size() != b.x.size() || a.y.size() != b.y.size() || a.x != b.x) continue;
        // Points where the two curves cannot be told apart.
        std::vector<char> same(a.x.size());
        std::size_t equal = 0;
        for (std::size_t k = 0; k < a.x.size(); ++k) {
          const double ya = transform(a.y[k], spec.log_y), yb = transform(b.y[k], spec.log_y);
          same[k] = (std::isnan(ya) && std::isnan(yb)) || std::abs(ya - yb) <= tol;
          equal += same[k] ? 1 : 0;
        }
        if (equal == a.x.size()) {  // the whole curve: another style on top of a thicker line
          taken.push_back(style[i]);
          width[i] = std::max(width[i], 3.0);
          continue;
        }
        // Part of the curve, over at least a fifth of the x range (shorter overlaps, such as
        // runs that start from one initial state, are plain to see): the one below is drawn
        // thicker.
        const double span = a.x.back() - a.x.front();
        for (std::size_t k = 0; k + 2 < same.size(); ++k) {
          if (!same[k] || !same[k + 1] || !same[k + 2]) continue;
          std::size_t e = k + 2;
          while (e + 1 < same.size() && same[e + 1]) ++e;
          if (!(std::abs(a.x[e] - a.x[k]) >= 0.2 * std::abs(span))) { k = e; continue; }
          width[i] = std::max(width[i], 3.0);
          ++overlapping;
          break;  // one per pair: the first run
        }
      }
      if (taken.empty()) continue;
      for (LineStyle candidate : {LineStyle::Dashed, LineStyle::LongDashed, LineStyle::Dotted, LineStyle::Solid})
        if (std::find(taken.begin(), taken.end(), candidate) == taken.end()) { style[j] = candidate; break; }
      width[j] = std::min(width[j], 1.4);
      ++coinciding;
    }
  }
  if (coinciding + overlapping > 0)
    notes.push_back(coinciding > 0 ? fmt::format("{} curve(s) coincide with another: drawn in another line style over a "
                                                 "thicker one{}",
                                                 coinciding, overlapping > 0 ? "; others share stretches" : "")
                                   : std::string("curves that share a stretch are drawn over a thicker line"));
  for (const std::string& n : spec.notes) notes.push_back(n);

  // ---- legend entries ----
  std::vector<LegendEntry> legend;
  for (const PlotBand& b : spec.bands)
    if (!b.label.empty()) legend.push_back({b.label, b.color, LineStyle::Solid, 1.0, false, true, b.opacity});
  for (std::size_t i = 0; i < count; ++i) {
    const PlotSeries& s = spec.series[i];
    if (!s.label.empty()) legend.push_back({s.label, series_color(s, i), style[i], width[i], s.points, false, 1.0});
  }
  for (const PlotLevel& l : spec.levels)
    if (!l.label.empty()) legend.push_back({l.label, l.color > 0 ? l.color : 15, LineStyle::Dashed, 1.0, false, false, 1.0});

  // ---- layout in pixels ----
  Layout L;
  const double W = spec.width, H = spec.height;
  const bool legend_right = !legend.empty() && !spec.legend_bottom;
  double legend_w = 0.0;
  for (const LegendEntry& e : legend) legend_w = std::max(legend_w, text_width_px(e.label, kSmall));
  legend_w = legend.empty() ? 0.0 : std::min(legend_w, 520.0) + 70.0;
  const double legend_rows_h = legend.empty() ? 0.0 : kRowPx * static_cast<double>(legend.size()) + 12.0;
  const double notes_h = notes.empty() ? 0.0 : kRowPx * static_cast<double>(notes.size()) + 6.0;
  const double bottom_extra = notes_h + (legend_right || legend.empty() ? 0.0 : legend_rows_h);

  // Marker labels above the frame, beside their line: rows assigned greedily by overlap.
  L.vx0 = 0.10 * W;
  L.vx1 = 0.95 * W;
  using plot_layout::MarkerLabel;
  std::vector<MarkerLabel> labels;
  for (const PlotMarker& mk : spec.markers) {
    const double x = transform(mk.x, spec.log_x);
    if (!std::isfinite(x) || x < xmin || x > xmax || mk.label.empty()) continue;
    const double xp = L.vx0 + (x - xmin) / (xmax - xmin) * (L.vx1 - L.vx0);
    labels.push_back({.x_px = xp, .w = text_width_px(mk.label, kSmall), .m = &mk});
  }
  // The strip spans the page, the legend column included (the legend starts below the strip).
  const double strip_right = (legend_right ? W + legend_w + 10.0 : W) - 4.0;
  const int rows = plot_layout::place_marker_labels(labels, L.vx0, strip_right);
  L.marker_rows = rows;
  const double strip_h = L.marker_rows * kRowPx + (L.marker_rows ? 6.0 : 0.0);

  L.page_w = W + (legend_right ? legend_w + 10.0 : 0.0);
  L.page_h = H + strip_h + bottom_extra;
  L.vy0 = bottom_extra + 0.12 * H;
  L.vy1 = bottom_extra + 0.90 * H;
  L.legend_x = legend_right ? W + 5.0 : L.vx0;
  L.legend_top = legend_right ? L.vy1 : notes_h + legend_rows_h - 6.0;
  L.notes_top = notes_h - 4.0;

  // ---- render ----
  char* buffer = nullptr;
  std::size_t size = 0;
  FILE* mem = open_memstream(&buffer, &size);
  if (!mem) return {};
  PLINT stream = 0;
  plmkstrm(&stream);
  plsdev("svg");
  plsfile(mem);
  plspage(72.0, 72.0, static_cast<PLINT>(std::lround(L.page_w)), static_cast<PLINT>(std::lround(L.page_h)), 0, 0);
  constexpr int kEntries = kColors + 2;
  int r[kEntries], g[kEntries], b[kEntries];
  for (int i = 0; i < kEntries; ++i) {
    const int c = i < kColors ? i : 0;
    r[i] = kPalette[c][0]; g[i] = kPalette[c][1]; b[i] = kPalette[c][2];
  }
  plscmap0(r, g, b, kEntries);
  plinit();
  plscol0a(kWhiteBox, 255, 255, 255, 0.8);
  pladv(0);
  plschr(kCharMm, 1.0);

  const double vx0 = L.vx0 / L.page_w, vx1 = L.vx1 / L.page_w, vy0 = L.vy0 / L.page_h, vy1 = L.vy1 / L.page_h;
  plvpor(vx0, vx1, vy0, vy1);
  plwind(xmin, xmax, ymin, ymax);
  plcol0(1);
  plwidth(1.0);
  // Axes: PLplot's own ticks, except a log axis with fewer than two decades inside (it would
  // carry one label or none): that one is labelled in its own units below.
  const bool small_x = spec.log_x && needs_small_log_ticks(xmin, xmax);
  const bool small_y = spec.log_y && needs_small_log_ticks(ymin, ymax);
  plbox(small_x ? "bc" : spec.log_x ? "bcnstl" : "bcnst", 0.0, 0, small_y ? "bcv" : spec.log_y ? "bcnstlv" : "bcnstv",
        0.0, 0);
  // Linear ticks crowd towards the top of a log axis: every tick is drawn, but a label only
  // where it clears the one before it.
  if (small_y) {
    double last_px = -kInfinity;
    for (double v : small_log_ticks(ymin, ymax)) {
      const double y = std::log10(v), tick = 0.012 * (xmax - xmin);
      pljoin(xmin, y, xmin + tick, y);
      pljoin(xmax, y, xmax - tick, y);
      const double px = (y - ymin) / (ymax - ymin) * (L.vy1 - L.vy0);
      if (px - last_px < 1.6 * kCharPx) continue;
      last_px = px;
      plmtex("lv", 0.6, (y - ymin) / (ymax - ymin), 1.0, fmt::format("{:g}", v).c_str());
    }
  }
  if (small_x) {
    double last_right = -kInfinity;
    for (double v : small_log_ticks(xmin, xmax)) {
      const double x = std::log10(v), tick = 0.018 * (ymax - ymin);
      pljoin(x, ymin, x, ymin + tick);
      pljoin(x, ymax, x, ymax - tick);
      const std::string label = fmt::format("{:g}", v);
      const double px = (x - xmin) / (xmax - xmin) * (L.vx1 - L.vx0), half = 0.5 * text_width_px(label, 1.0);
      if (px - half < last_right + kCharPx) continue;
      last_right = px + half;
      plmtex("b", 1.5, (x - xmin) / (xmax - xmin), 0.5, label.c_str());
    }
  }
  pllab(spec.x_label.c_str(), spec.y_label.c_str(), "");

  // Window geometry for pixel-space decimation.
  const double sx = (L.vx1 - L.vx0) / (xmax - xmin), sy = (L.vy1 - L.vy0) / (ymax - ymin);

  // Bands under everything.
  for (const PlotBand& band : spec.bands) {
    std::vector<double> bx, lo, hi;
    for (std::size_t i = 0; i < band.x.size() && i < band.lower.size() && i < band.upper.size(); ++i) {
      const double x = transform(band.x[i], spec.log_x), yl = transform(band.lower[i], spec.log_y),
                   yh = transform(band.upper[i], spec.log_y);
      if (std::isfinite(x) && std::isfinite(yl) && std::isfinite(yh)) {
        bx.push_back(x);
        lo.push_back(std::clamp(yl, ymin, ymax));
        hi.push_back(std::clamp(yh, ymin, ymax));
      }
    }
    if (bx.size() < 2) continue;
    auto px = [&](const std::vector<double>& ys) {
      std::vector<double> X(bx.size()), Y(bx.size());
      for (std::size_t i = 0; i < bx.size(); ++i) { X[i] = (bx[i] - xmin) * sx; Y[i] = (ys[i] - ymin) * sy; }
      return decimate_polyline(X, Y, 0.3);
    };
    const std::vector<std::size_t> upper = px(hi), lower = px(lo);
    std::vector<double> polx, poly;
    for (std::size_t i : upper) { polx.push_back(bx[i]); poly.push_back(hi[i]); }
    for (auto it = lower.rbegin(); it != lower.rend(); ++it) { polx.push_back(bx[*it]); poly.push_back(lo[*it]); }
    set_fill(band.color, band.opacity);
    plfill(static_cast<PLINT>(polx.size()), polx.data(), poly.data());
  }

  // Levels (horizontal reference lines).
  for (const PlotLevel& l : spec.levels) {
    const double y = transform(l.y, spec.log_y);
    if (!std::isfinite(y) || y < ymin || y > ymax) continue;
    plcol0(l.color > 0 ? l.color : 15);
    pllsty(pl_style(LineStyle::Dashed));
    plwidth(1.4);
    pljoin(xmin, y, xmax, y);
    pllsty(1);
    plwidth(1.0);
  }

  // Series.
  struct EndNote { double x, y; std::string text; int color; };
  std::vector<EndNote> end_notes;
  for (std::size_t si = 0; si < count; ++si) {
    const PlotSeries& s = spec.series[si];
    plcol0(series_color(s, si));
    pllsty(pl_style(style[si]));
    plwidth(width[si]);
    std::vector<double> X, Y, PX, PY;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      const double x = transform(s.x[i], spec.log_x), y = transform(s.y[i], spec.log_y);
      X.push_back(x);
      Y.push_back(y);
      PX.push_back(std::isfinite(x) ? (x - xmin) * sx : x);
      PY.push_back(std::isfinite(y) ? (y - ymin) * sy : y);
    }
    if (s.points) {
      std::vector<double> xs, ys;
      for (std::size_t i = 0; i < X.size(); ++i)
        if (std::isfinite(X[i]) && std::isfinite(Y[i])) { xs.push_back(X[i]); ys.push_back(Y[i]); }
      if (!xs.empty()) plpoin(static_cast<PLINT>(xs.size()), xs.data(), ys.data(), 17);
    } else {
      std::vector<double> xs, ys;
      auto flush = [&] {
        if (xs.size() > 1) plline(static_cast<PLINT>(xs.size()), xs.data(), ys.data());
        else if (xs.size() == 1) plpoin(1, xs.data(), ys.data(), 17);
        xs.clear(); ys.clear();
      };
      for (std::size_t i : decimate_polyline(PX, PY)) {
        if (std::isfinite(X[i]) && std::isfinite(Y[i])) { xs.push_back(X[i]); ys.push_back(Y[i]); }
        else flush();
      }
      flush();
    }
    if (!s.end_note.empty()) {
      for (std::size_t i = X.size(); i-- > 0;) {
        if (std::isfinite(X[i]) && std::isfinite(Y[i]) && Y[i] >= ymin && Y[i] <= ymax && X[i] >= xmin && X[i] <= xmax) {
          end_notes.push_back({X[i], Y[i], s.end_note, series_color(s, si)});
          break;
        }
      }
    }
  }
  pllsty(1);
  plwidth(1.0);

  // Marker lines (the labels go above the frame).
  for (const PlotMarker& mk : spec.markers) {
    const double x = transform(mk.x, spec.log_x);
    if (!std::isfinite(x) || x < xmin || x > xmax) continue;
    plcol0(15);
    pllsty(3);
    pljoin(x, ymin, x, ymax);
    pllsty(1);
  }

  // ---- overlays in page pixels ----
  plvpor(0.0, 1.0, 0.0, 1.0);
  plwind(0.0, L.page_w, 0.0, L.page_h);
  auto to_px = [&](double x, double y) { return std::pair{L.vx0 + (x - xmin) * sx, L.vy0 + (y - ymin) * sy}; };
  constexpr double text_dy = 0.0;  // plptex centres text vertically on its reference point

  // Level labels: above their line at the left of the frame, on a white box.
  for (const PlotLevel& l : spec.levels) {
    const double y = transform(l.y, spec.log_y);
    if (!std::isfinite(y) || y < ymin || y > ymax || l.label.empty()) continue;
    const auto [px, py] = to_px(xmin, y);
    const double w = text_width_px(l.label, kSmall);
    const double top_y = std::min(py + kRowPx, L.vy1 - 1.0);
    white_box(px + 4.0, top_y - kRowPx + 2.0, px + 8.0 + w, top_y);
    plcol0(l.color > 0 ? l.color : 15);
    page_text(px + 6.0, top_y - 0.5 * kRowPx - text_dy + 1.0, 0.0, l.label, kSmall);
  }
  // End notes: a cross on the point, the text beside it on a white box.
  for (const EndNote& e : end_notes) {
    const auto [px, py] = to_px(e.x, e.y);
    plcol0(e.color);
    const double cx[1] = {px}, cy[1] = {py};
    plpoin(1, cx, cy, 5);
    const double w = text_width_px(e.text, kSmall);
    // The text starts clear of the cross's glyph (about 10 px wide).
    const bool left = px + 14.0 + w > L.vx1;
    const double x0 = left ? px - 14.0 - w : px + 12.0;
    const double ty = std::clamp(py, L.vy0 + kRowPx, L.vy1 - kRowPx);
    white_box(x0 - 2.0, ty - 0.5 * kRowPx, x0 + w + 2.0, ty + 0.5 * kRowPx);
    plcol0(1);
    page_text(x0, ty - text_dy, 0.0, e.text, kSmall);
  }
  // Marker labels: in the strip above the frame, beside their line (which rises to them).
  for (const MarkerLabel& ml : labels) {
    const double row_y = L.vy1 + 4.0 + kRowPx * (ml.row + 0.5);
    plcol0(15);
    pllsty(3);
    pljoin(ml.x_px, L.vy1, ml.x_px, row_y + 0.5 * kRowPx);
    pllsty(1);
    plcol0(1);
    page_text(ml.left ? ml.x_px - 6.0 : ml.x_px + 6.0, row_y - text_dy, ml.left ? 1.0 : 0.0, ml.m->label, kSmall);
  }
  // Title above everything.
  plcol0(1);
  page_text(0.5 * W, L.vy1 + strip_h + 0.045 * H, 0.5, spec.title, 1.0);

  // Legend, outside the data.
  if (!legend.empty()) {
    const double x = L.legend_x;
    double y = L.legend_top;
    for (const LegendEntry& e : legend) {
      const double cy = y - 0.5 * kRowPx;
      if (e.band) {
        set_fill(e.color, e.opacity);
        const double bx[4] = {x, x + 40.0, x + 40.0, x}, by[4] = {cy - 5.0, cy - 5.0, cy + 5.0, cy + 5.0};
        plfill(4, bx, by);
      } else {
        plcol0(e.color);
        pllsty(pl_style(e.style));
        plwidth(e.width);
        if (e.points) {
          const double px[1] = {x + 20.0}, py[1] = {cy};
          plpoin(1, px, py, 17);
        } else {
          pljoin(x, cy, x + 40.0, cy);
        }
        pllsty(1);
        plwidth(1.0);
      }
      plcol0(1);
      page_text(x + 48.0, cy - text_dy, 0.0, e.label, kSmall);
      y -= kRowPx;
    }
  }
  // Notes below the axis label.
  plcol0(1);
  for (std::size_t k = 0; k < notes.size(); ++k)
    page_text(L.vx0 - 0.06 * W, L.notes_top - kRowPx * (static_cast<double>(k) + 0.5) - text_dy, 0.0, notes[k], kSmall);

  plend1();  // closes `mem` (PLplot fcloses its output file), which finalizes buffer and size
  std::string svg(buffer, size);
  std::free(buffer);
  return svg;
}

}  // namespace sjacert
