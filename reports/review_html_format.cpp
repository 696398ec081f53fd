// The small formatting helpers of the review report (reports/review_html_parts.hpp).
#include "reports/review_html_parts.hpp"

#include <cctype>
#include <cmath>
#include <sstream>

#include <fmt/format.h>

#include "reports/review_report.hpp"

namespace sjacert::review_parts {

const json& at(const json& j, std::initializer_list<const char*> path) {
  static const json kNull = nullptr;
  const json* p = &j;
  for (const char* k : path) {
    if (!p->is_object()) return kNull;
    const auto it = p->find(k);
    if (it == p->end()) return kNull;
    p = &*it;
  }
  return *p;
}

std::string text(const json& v) { return v.is_string() ? v.get<std::string>() : v.is_null() ? std::string() : v.dump(); }

std::string h(const std::string& s) { return html_escape(s); }
std::string hnum(const json& v, int digits) { return h(format_json_value(v, digits)); }

std::string vector_html(const json& v, int digits) {
  if (!v.is_array()) return hnum(v, digits);
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + format_json_value(v[i], digits);
  return h(s + "]");
}

std::string matrix_html(const json& M, int digits) {
  if (!M.is_array() || M.empty()) return "<span class=\"na\">n/a</span>";
  std::string s = "<table class=\"matrix\">";
  for (const json& row : M) {
    s += "<tr>";
    if (row.is_array())
      for (const json& x : row) s += "<td>" + hnum(x, digits) + "</td>";
    else
      s += "<td>" + hnum(row, digits) + "</td>";
    s += "</tr>";
  }
  return s + "</table>";
}

std::string matrix_html(const Eigen::MatrixXd& M, int digits) {
  std::string s = "<table class=\"matrix\">";
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    s += "<tr>";
    for (Eigen::Index j = 0; j < M.cols(); ++j) s += "<td>" + h(fmt::format("{:.{}g}", M(i, j), digits)) + "</td>";
    s += "</tr>";
  }
  return s + "</table>";
}

std::string vector_html(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + format_number(v(i));
  return h(s + "]");
}

/// Names of the paper's symbols in ASCII (as the text outputs write them) → their letters.
std::string pretty(std::string t) {
  static const std::pair<const char*, const char*> kSymbols[] = {
      {"theta_hat", "θ̂"}, {"theta1", "θ1"},    {"theta2", "θ2"},       {"epsilon_sat", "ε_sat"},
      {"epsilon", "ε"},         {"zeta_dNd1", "ζ_Ṅd1"}, {"zeta_Nd1", "ζ_Nd1"}, {"beta", "β"},
      {"lambda_min", "λ_min"},  {"lambda0", "λ0"},   {"lambda", "λ"},        {"rho2", "ρ2"},
      {"gamma", "γ"},           {"mu1", "μ1"},       {"Omega", "Ω"}};
  auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; };
  for (const auto& [from, to] : kSymbols) {
    const std::string f = from;
    for (std::size_t p = t.find(f); p != std::string::npos; p = t.find(f, p)) {
      const bool starts = p == 0 || !word(t[p - 1]);
      if (!starts) { p += f.size(); continue; }
      t.replace(p, f.size(), to);
      p += std::string(to).size();
    }
  }
  return t;
}

/// The summary's label of a guarantee kind.
std::string guarantee_label(const std::string& kind) {
  if (kind == "verified") return "interval-verified";
  if (kind == "none") return "—";
  return kind;
}

/// A long explanation folds into a <details> element (its first part stays visible).
std::string fold(const std::string& message, std::size_t visible) {
  if (message.size() <= visible + 20) return h(message);
  std::size_t cut = message.find_first_of(";:(", visible / 2);
  if (cut == std::string::npos || cut > visible) cut = message.rfind(' ', visible);
  if (cut == std::string::npos) cut = visible;
  return "<details><summary>" + h(message.substr(0, cut)) + " &hellip;</summary>" + h(message.substr(cut)) + "</details>";
}

/// The shortest decimal that reads back to the same double (for data attributes).
std::string exact_number(const json& v) { return v.is_number() ? v.dump() : "null"; }

const char* status_label(const std::string& status) {
  if (status == "holds") return "holds";
  if (status == "fails") return "fails";
  return "not covered";
}

std::string badge(const std::string& status) {
  return fmt::format("<span class=\"badge {}\">{}</span>", h(status), status_label(status));
}

/// "not run" / "not available" block for an optional section.
std::string absent_section(const json& result) {
  const std::string status = text(at(result, {"status"}));
  return fmt::format("<p class=\"absent\" data-status=\"{}\"><strong>{}</strong> &mdash; {}</p>\n", h(status),
                     status == "not_available" ? "Not available" : "Not run", h(text(at(result, {"message"}))));
}

bool present(const json& result) {
  const std::string status = text(at(result, {"status"}));
  return result.is_object() && status != "not_run" && status != "not_available";
}

/// Comment text with ASSUMPTION markers emphasised.
std::string source_html(const std::string& comment) {
  std::string out;
  std::istringstream in(comment);
  for (std::string line; std::getline(in, line);) {
    std::size_t start = line.find_first_not_of("# ");
    line = start == std::string::npos ? std::string() : line.substr(start);
    if (line.empty()) continue;
    std::string e = h(line);
    const std::string mark = "ASSUMPTION";
    if (const auto p = e.find(mark); p != std::string::npos)
      e = e.substr(0, p) + "<strong class=\"assumption\">ASSUMPTION</strong>" + e.substr(p + mark.size());
    out += (out.empty() ? "" : " ") + e;
  }
  return out;
}
}  // namespace sjacert::review_parts
