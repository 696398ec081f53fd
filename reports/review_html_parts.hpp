#pragma once
/// Internal to reports/ (not installed): the pieces of the review report (reports/review_report.hpp)
/// — the small formatting helpers that read certificate.json, and one function per section.
/// Every section reads the certificate, so the report and the certificate cannot disagree.
#include <cstddef>
#include <initializer_list>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "analysis/review/review.hpp"
#include "reports/number_format.hpp"
#include "reports/review_report.hpp"

namespace sjacert::review_parts {

using nlohmann::json;

// --- small formatting helpers (review_html_format.cpp) ---------------------------------------

/// The member at `path`, or null when any step is missing.
const json& at(const json& j, std::initializer_list<const char*> path);
/// A string's text, "" for null, the JSON of anything else.
std::string text(const json& v);
std::string h(const std::string& s);
std::string hnum(const json& v, int digits = 6);
std::string vector_html(const json& v, int digits = 6);
std::string matrix_html(const json& M, int digits = 6);
std::string matrix_html(const Eigen::MatrixXd& M, int digits = 6);
std::string vector_html(const Eigen::VectorXd& v);
/// Names of the paper's symbols in ASCII (as the text outputs write them) → their letters.
std::string pretty(std::string t);
/// The summary's label of a guarantee kind.
std::string guarantee_label(const std::string& kind);
/// A long explanation folds into a <details> element (its first part stays visible).
std::string fold(const std::string& message, std::size_t visible = 110);
/// The shortest decimal that reads back to the same double (for data attributes).
std::string exact_number(const json& v);
const char* status_label(const std::string& status);
std::string badge(const std::string& status);
/// "not run" / "not available" block for an optional section.
std::string absent_section(const json& result);
bool present(const json& result);
/// Comment text with ASSUMPTION markers emphasised.
std::string source_html(const std::string& comment);

// --- the scenario and the certificate's results (review_html_sections.cpp) -------------------

std::string scenario_section(const ReviewResult& r, const json& cert);
std::string summary_section(const json& cert);
/// "proofs: 6 hold, 2 fail; sampled: 3 hold, 0 fail; optimized: 1 hold, 0 fail; 1 not covered".
std::string kind_counts(const json& verdict);
std::string point_section(const json& cert);
std::string box_section(const json& cert);
std::string figures_html(const std::vector<ReviewFigure>& figures, const std::string& section);
std::string envelope_section(const json& cert, const std::vector<ReviewFigure>& figures);
std::string design_section(const json& cert);
std::string monte_carlo_section(const json& cert, const std::vector<ReviewFigure>& figures, bool quick);

// --- the stages and reproduction (review_html_stages.cpp) ------------------------------------

/// The verdict row of a condition, for the sections that repeat it (null when absent).
const json& verdict_of(const json& cert, const std::string& condition);
std::string verdict_line(const json& cert, const std::string& condition);
/// A text rendering of the stage (the one its own command prints), folded.
std::string text_block(const std::string& summary, const std::string& body);
std::string region_section(const ReviewResult& r, const json& cert, const std::vector<ReviewFigure>& figures);
std::string optimization_section(const ReviewResult& r, const json& cert, const std::vector<ReviewFigure>& figures);
/// The robustness stage: one sub-block per part (the worst case found by search, the margins).
std::string robustness_section(const ReviewResult& r, const json& cert, const std::vector<ReviewFigure>& figures);
std::string identification_section(const json& cert);
std::string reproduction_section(const json& cert);

}  // namespace sjacert::review_parts
