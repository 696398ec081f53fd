#pragma once
/// The renderings of a design review (analysis/review/review.hpp): the self-contained HTML report,
/// its figures and data, and the summary printed on a terminal.
///
/// report.html is one file: inline CSS and inline SVG figures, no script, no font, no request
/// of any kind, printable to PDF.  Its sections are read from certificate.json (so the report
/// and the certificate cannot disagree) and from the configuration (the scenario with the
/// source comment of every key).  The verdict table carries, on each row, the certificate's
/// condition, status and value as data attributes (data-condition, data-status, data-value:
/// the shortest decimal of the double) for machine checks.  Nothing here prints or writes.

#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/review/review.hpp"
#include "reports/simulation_figures.hpp"

namespace sjacert {

struct ReviewFigure {
  std::string file;     ///< "figures/envelope_epsilon.svg"
  std::string section;  ///< the report section: "envelope", "monte_carlo", "region", "optimization" or "robustness"
  std::string svg;
};

/// The files of the report beside report.html and certificate.json.
struct ReviewOutputs {
  /// The envelope figures, the paper-style Figures 2–9 of the Monte Carlo study, the region's
  /// figures (figures/region_*.svg, as `sjacert region --out`) and the optimization's
  /// (figures/optimize_*.svg, as `sjacert optimize --out`) and the error norm of the worst case
  /// found by search (figures/falsify_worst_error_norm.svg, Fig. 4 of `sjacert falsify --out`).
  std::vector<ReviewFigure> figures;
  /// (relative path, text): data/summary.csv, data/envelope.csv, data/orderings.csv,
  /// data/montecarlo_cases.csv, data/montecarlo_bands.csv, data/case_000.csv, data/region.csv —
  /// the data of the summary and the figures — and data/optimized_gains.toml (the optimized
  /// gains as a fragment to layer with --config) and data/falsify_worst.toml (the layer that
  /// replays the worst case found by search).
  std::vector<std::pair<std::string, std::string>> data;
};
/// The review's Monte Carlo figures built while the study runs: its sink() goes to
/// ReviewOptions::monte_carlo_series (the figures' statistics and case 0's series are what it
/// keeps).
class ReviewMonteCarloStream {
 public:
  explicit ReviewMonteCarloStream(const Scenario& scenario, int threads = 0);
  ~ReviewMonteCarloStream();
  ReviewMonteCarloStream(const ReviewMonteCarloStream&) = delete;
  ReviewMonteCarloStream& operator=(const ReviewMonteCarloStream&) = delete;
  /// Takes the slices in case order (it must outlive the review's run).
  std::function<void(std::span<const MonteCarloCase>)> sink();
  const MonteCarloFigureStream& figures() const { return *figures_; }
  /// Case 0's series, when case 0 was streamed with one.
  const TimeSeries* first_case() const { return first_case_ ? &*first_case_ : nullptr; }

 private:
  std::unique_ptr<MonteCarloFigureStream> figures_;
  std::optional<TimeSeries> first_case_;
  int threads_ = 0;
};

/// The files; `streamed`: the Monte Carlo figures as built during the run (else from the
/// cases' series, which the result then holds).
ReviewOutputs review_outputs(const ReviewResult& review, const ReviewMonteCarloStream* streamed = nullptr);

/// The report (see the file comment).
std::string review_html(const ReviewResult& review, const nlohmann::json& certificate,
                        const std::vector<ReviewFigure>& figures);

/// The verdict summary as text, for the terminal.
std::string review_text(const nlohmann::json& certificate);

/// Makes an SVG document embeddable in HTML: drops the XML declaration and DOCTYPE, lets it
/// scale to the page width, and prefixes its ids (and their url(#…) references) with `prefix`,
/// since several inline SVGs share one id namespace.
std::string inline_svg(const std::string& svg, const std::string& prefix, const std::string& label);

/// Text escaped for HTML content and attribute values.
std::string html_escape(const std::string& text);

}  // namespace sjacert
