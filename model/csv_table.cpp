#include "model/csv_table.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "model/input_error.hpp"

namespace sjacert {

namespace {

std::string_view trim(std::string_view s) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

std::string line_where(const std::string& source, int line) { return source + ":" + std::to_string(line); }

}  // namespace

std::optional<Eigen::Index> CsvTable::find(std::string_view name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<Eigen::Index>(i);
  return std::nullopt;
}

Eigen::Index CsvTable::require(std::string_view name) const {
  if (auto i = find(name)) return *i;
  std::string header;
  for (std::size_t i = 0; i < columns.size(); ++i) header += (i ? ", " : "") + columns[i];
  throw InputError(source, "missing required column '" + std::string(name) + "' (header: " + header + ")");
}

std::string CsvTable::where(Eigen::Index row) const {
  return line_where(source, lines[static_cast<std::size_t>(row)]);
}

std::string CsvTable::where(Eigen::Index row, Eigen::Index column) const {
  return where(row) + ": column '" + columns[static_cast<std::size_t>(column)] + "'";
}

CsvTable parse_csv_table(std::string_view text, const std::string& source) {
  CsvTable table;
  table.source = source;
  std::vector<double> cells;
  int line_number = 0;
  bool have_header = false;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t end = text.find('\n', pos);
    const std::string_view raw = text.substr(pos, end == std::string_view::npos ? std::string_view::npos : end - pos);
    pos = end == std::string_view::npos ? text.size() + 1 : end + 1;
    ++line_number;
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    const std::vector<std::string_view> fields = split(line);
    if (!have_header) {
      for (std::string_view f : fields) {
        if (f.empty()) throw InputError(line_where(source, line_number), "empty column name in the header");
        if (table.find(f))
          throw InputError(line_where(source, line_number), "column '" + std::string(f) + "' appears twice in the header");
        table.columns.emplace_back(f);
      }
      have_header = true;
      continue;
    }
    if (fields.size() != table.columns.size())
      throw InputError(line_where(source, line_number),
                       "expected " + std::to_string(table.columns.size()) + " fields (as in the header), got " +
                           std::to_string(fields.size()));
    for (std::size_t c = 0; c < fields.size(); ++c) {
      const std::string_view field = fields[c];
      // from_chars takes no leading '+'; a number written with one is still a number.
      const std::string_view f = field.size() > 1 && field.front() == '+' ? field.substr(1) : field;
      double value = 0.0;
      const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), value);
      const std::string where = line_where(source, line_number) + ": column '" + table.columns[c] + "'";
      if (f.empty() || ec != std::errc() || ptr != f.data() + f.size())
        throw InputError(where, "'" + std::string(field) + "' is not a number");
      if (!std::isfinite(value)) throw InputError(where, "'" + std::string(field) + "' is not a finite number");
      cells.push_back(value);
    }
    table.lines.push_back(line_number);
  }
  if (!have_header) throw InputError(source, "empty file: expected a header row of column names");
  const auto rows = static_cast<Eigen::Index>(table.lines.size());
  const auto cols = static_cast<Eigen::Index>(table.columns.size());
  table.values = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      cells.data(), rows, cols);
  return table;
}

CsvTable read_csv_table(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a directory, not a CSV file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path, "read error");
  return parse_csv_table(buffer.str(), path);
}

}  // namespace sjacert
