// The Monte Carlo figures and band table built case by case (MonteCarloFigureStream), and the
// streamed study (MonteCarloOptions::series_sink) that feeds them.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "analysis/simulation/monte_carlo.hpp"
#include "reports/simulation_figures.hpp"
#include "model/input_error.hpp"
#include "support/option_refusal.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

namespace {

MonteCarloOptions short_study(std::int64_t cases, std::uint64_t seed) {
  MonteCarloOptions o;
  o.settings.cases = cases;
  o.settings.seed = seed;
  o.simulation.horizon = 0.6;
  o.simulation.step = 2e-3;
  o.simulation.record_interval = 0.02;
  o.recording = SeriesRecording::Record;
  o.box = DeviationBox{RelativeBounds::symmetric(Eigen::VectorXd::Constant(3, 0.4)),
                       RelativeBounds::symmetric(Eigen::VectorXd::Constant(3, 0.4))};
  return o;
}

Scenario small_scenario() {
  Scenario s = testing::shaped_loop(2, 3);
  return s;
}

/// The type-7 quantile by sorting (a second method: a full sort, not nth_element).
double sorted_quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double h = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= v.size()) return v[lo];
  return v[lo] + (h - static_cast<double>(lo)) * (v[lo + 1] - v[lo]);
}

/// Row k of the band table as numbers (after the optional "# " line and the header).
std::vector<std::vector<double>> table(const std::string& csv) {
  std::vector<std::vector<double>> rows;
  std::size_t at = 0;
  bool header = true;
  while (at < csv.size()) {
    const std::size_t end = csv.find('\n', at);
    const std::string line = csv.substr(at, end - at);
    at = end + 1;
    if (line.empty() || line[0] == '#') continue;
    if (header) { header = false; continue; }
    std::vector<double> row;
    std::size_t p = 0;
    while (p <= line.size()) {
      const std::size_t q = std::min(line.find(',', p), line.size());
      row.push_back(std::stod(line.substr(p, q - p)));
      p = q + 1;
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

/// The text of an SVG: its character references decoded, its tags removed.
std::string svg_text(const std::string& svg) {
  std::string out;
  bool tag = false;
  for (std::size_t i = 0; i < svg.size(); ++i) {
    if (svg[i] == '<') tag = true;
    else if (svg[i] == '>') tag = false;
    else if (!tag && svg.compare(i, 3, "&#x") == 0) {
      const std::size_t end = svg.find(';', i);
      out += static_cast<char>(std::stoi(svg.substr(i + 3, end - i - 3), nullptr, 16));
      i = end;
    } else if (!tag) out += svg[i];
  }
  return out;
}

}  // namespace

TEST_CASE("the band table equals min, max and quantiles computed by sorting every case", "[reports][figures]") {
  const Scenario s = small_scenario();
  const MonteCarloResult r = run_monte_carlo(s, short_study(90, 7));
  const std::string csv = monte_carlo_bands_csv(s, r);
  CHECK(csv.rfind("t,norm_e_min", 0) == 0);  // every case in the quantiles: no "sampled" line
  const auto rows = table(csv);
  const TimeSeries& grid = r.cases.front().simulation.series;
  REQUIRE(static_cast<Eigen::Index>(rows.size()) == grid.samples());
  const int n = s.n(), m = s.m();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    CHECK(rows[k][0] == grid.t(static_cast<Eigen::Index>(k)));
    for (int id = 0; id < 1 + n + 2 * m; ++id) {
      std::vector<double> v;
      for (const MonteCarloCase& c : r.cases) {
        if (c.simulation.status != SimulationStatus::Completed) continue;
        const TimeSeries& ts = c.simulation.series;
        const auto kk = static_cast<Eigen::Index>(k);
        v.push_back(id == 0 ? ts.e.row(kk).norm() : id <= n ? ts.e(kk, id - 1) : id <= n + m ? ts.u(kk, id - 1 - n) : ts.v(kk, id - 1 - n - m));
      }
      const double* q = &rows[k][1 + 5 * static_cast<std::size_t>(id)];
      CHECK(q[0] == *std::min_element(v.begin(), v.end()));
      CHECK(q[4] == *std::max_element(v.begin(), v.end()));
      // The printed digits (17 significant) of the same double, up to the interpolation's rounding.
      for (const auto& [col, p] : {std::pair{1, 0.05}, std::pair{2, 0.5}, std::pair{3, 0.95}})
        CHECK(std::abs(q[col] - sorted_quantile(v, p)) <= 1e-15 * (1.0 + std::abs(q[col])));
    }
  }
}

TEST_CASE("the figures and band table do not depend on the order the cases arrive in", "[reports][figures]") {
  const Scenario s = small_scenario();
  const MonteCarloResult r = run_monte_carlo(s, short_study(120, 11));
  std::mt19937 rng(5);
  for (std::int64_t sample : {std::int64_t{1000}, std::int64_t{30}}) {
    MonteCarloFigureOptions fo;
    fo.quantile_sample = sample;
    MonteCarloFigureStream ordered(s, fo), shuffled(s, fo);
    std::vector<const MonteCarloCase*> order;
    for (const MonteCarloCase& c : r.cases) {
      ordered.add(c);
      order.push_back(&c);
    }
    std::shuffle(order.begin(), order.end(), rng);
    for (const MonteCarloCase* c : order) shuffled.add(*c);
    CHECK(ordered.bands_csv() == shuffled.bands_csv());
    // In slices of 17 over two threads: the same as one at a time.
    MonteCarloFigureStream sliced(s, fo);
    for (std::size_t first = 0; first < r.cases.size(); first += 17)
      sliced.add(std::span(r.cases).subspan(first, std::min<std::size_t>(17, r.cases.size() - first)), 2);
    CHECK(sliced.bands_csv() == ordered.bands_csv());
    CHECK(sliced.figures(r.simulation.horizon) == ordered.figures(r.simulation.horizon));
    CHECK(ordered.figures(r.simulation.horizon) == shuffled.figures(r.simulation.horizon));
    CHECK(ordered.quantile_cases() == std::min<std::int64_t>(sample, r.total - r.diverged));
  }
}

TEST_CASE("above the quantile sample the band table says so and its quantiles stay inside the bands", "[reports][figures]") {
  const Scenario s = small_scenario();
  const MonteCarloResult r = run_monte_carlo(s, short_study(150, 3));
  MonteCarloFigureOptions fo;
  fo.quantile_sample = 40;
  const std::string csv = monte_carlo_bands_csv(s, r, fo);
  CHECK_THAT(csv, Catch::StartsWith("# min and max over the") &&
                      Catch::Contains("uniform sample of 40"));
  const std::string full = monte_carlo_bands_csv(s, r);
  const auto a = table(csv), b = table(full);
  REQUIRE(a.size() == b.size());
  for (std::size_t k = 0; k < a.size(); ++k)
    for (std::size_t q = 1; q < a[k].size(); q += 5) {
      CHECK(a[k][q] == b[k][q]);          // min over every case
      CHECK(a[k][q + 4] == b[k][q + 4]);  // max over every case
      CHECK(a[k][q] <= a[k][q + 1]);
      CHECK(a[k][q + 1] <= a[k][q + 2]);
      CHECK(a[k][q + 2] <= a[k][q + 3]);
      CHECK(a[k][q + 3] <= a[k][q + 4]);
    }
  // The figure's note says the quantiles are sampled.
  MonteCarloFigureStream stream(s, fo);
  for (const MonteCarloCase& c : r.cases) stream.add(c);
  bool noted = false;
  for (const auto& [name, svg] : stream.figures(r.simulation.horizon))
    noted = noted || svg_text(svg).find("uniform sample of 40") != std::string::npos;
  CHECK(noted);
}

TEST_CASE("a streamed study hands every case with its series to the sink, slice by slice, with the same bits",
          "[analysis][montecarlo][figures]") {
  const Scenario s = small_scenario();
  for (std::int64_t slice : {std::int64_t{1}, std::int64_t{7}, std::int64_t{64}}) {
    MonteCarloOptions kept = short_study(45, 13);
    kept.threads = 2;
    const MonteCarloResult whole = run_monte_carlo(s, kept);
    MonteCarloOptions streamed = kept;
    streamed.slice_cases = slice;
    std::vector<std::int64_t> seen;
    bool same_series = true;
    std::size_t slices = 0;
    streamed.series_sink = [&](std::span<const MonteCarloCase> cases) {
      ++slices;
      CHECK(static_cast<std::int64_t>(cases.size()) <= slice);
      for (const MonteCarloCase& c : cases) {
      seen.push_back(c.index);
      const TimeSeries& a = c.simulation.series;
      const TimeSeries& b = whole.cases[static_cast<std::size_t>(c.index)].simulation.series;
      same_series = same_series && a.t == b.t && a.x == b.x && a.e == b.e && a.u == b.u && a.v == b.v &&
                    a.xm == b.xm && a.f == b.f && a.u_d == b.u_d && a.clipped == b.clipped;
      }
    };
    const MonteCarloResult r = run_monte_carlo(s, streamed);
    REQUIRE(seen.size() == 45);
    CHECK(slices == static_cast<std::size_t>((45 + slice - 1) / slice));
    for (std::size_t i = 0; i < seen.size(); ++i) CHECK(seen[i] == static_cast<std::int64_t>(i));
    CHECK(same_series);
    REQUIRE(r.cases.size() == whole.cases.size());
    for (std::size_t i = 0; i < r.cases.size(); ++i) {
      CHECK(r.cases[i].simulation.series.samples() == 0);
      CHECK(r.cases[i].simulation.summary.max_error == whole.cases[i].simulation.summary.max_error);
      CHECK(r.cases[i].simulation.summary.tail_max_error == whole.cases[i].simulation.summary.tail_max_error);
      CHECK(r.cases[i].converged == whole.cases[i].converged);
    }
    CHECK(r.worst_index == whole.worst_index);
  }
}

TEST_CASE("the figure stream's memory does not grow with the number of cases", "[reports][figures]") {
  const Scenario s = small_scenario();
  const MonteCarloResult r = run_monte_carlo(s, short_study(400, 17));
  MonteCarloFigureOptions fo;
  fo.quantile_sample = 50;
  MonteCarloFigureStream stream(s, fo);
  const TimeSeries& one = r.cases.front().simulation.series;
  const double series = 8.0 * static_cast<double>(one.t.size() + one.x.size() + one.xm.size() + one.e.size() + one.f.size() +
                                                  one.u_d.size() + one.u.size() + one.v.size()) +
                        static_cast<double>(one.clipped.size());
  const double signals = 1.0 + s.n() + 2.0 * s.m();
  const double samples = static_cast<double>(one.samples());
  // Kept: the first case, the worst ones and the first stopped ones; per-time min and max; the sample.
  const double bound = (1.0 + fo.worst_cases + fo.diverged_notes) * series + 2.0 * 8.0 * signals * samples +
                       static_cast<double>(fo.quantile_sample) * 8.0 * (signals * samples + 1.0);
  double largest = 0.0;
  for (const MonteCarloCase& c : r.cases) {
    stream.add(c);
    largest = std::max(largest, stream.bytes());
  }
  CHECK(stream.cases() == 400);
  CHECK(largest <= std::max(bound, (fo.trace_limit + 1.0) * series + 2.0 * 8.0 * signals * samples +
                                       static_cast<double>(fo.quantile_sample) * 8.0 * (signals * samples + 1.0)));
  CHECK(stream.bytes() <= bound);
}

TEST_CASE("the figure options refuse a field out of its range, naming it", "[reports][figures][options]") {
  using sjacert::testing::refused;
  using F = MonteCarloFigureOptions;
  CHECK_NOTHROW(F{}.validate());
  refused<F>("trace_limit", [](F& o) { o.trace_limit = -1; });
  refused<F>("worst_cases", [](F& o) { o.worst_cases = -1; });
  refused<F>("diverged_notes", [](F& o) { o.diverged_notes = -1; });
  refused<F>("quantile_sample", [](F& o) { o.quantile_sample = 0; });
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()})
    refused<F>("quantile_sample_bytes", [bad](F& o) { o.quantile_sample_bytes = bad; });
  // The edges of each range pass: no traces, no worst case, no note, a one-case sample.
  F edge;
  edge.trace_limit = 0;
  edge.worst_cases = 0;
  edge.diverged_notes = 0;
  edge.quantile_sample = 1;
  edge.quantile_sample_bytes = 1e-300;
  CHECK_NOTHROW(edge.validate());
  // The stream refuses what its options refuse.
  F bad;
  bad.quantile_sample = 0;
  CHECK_THROWS_AS(MonteCarloFigureStream(testing::bantam(), bad), InputError);
}
