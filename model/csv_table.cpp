#include "model/csv_table.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "model/input_error.hpp"
#include "model/validation.hpp"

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

/// Text of the file quoted in a message: control bytes (and DEL) written as \xNN, so that a
/// message is one line, printable, and never cut (a NUL would end it as a C string).
std::string printable(std::string_view text) {
  std::string out;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[byte >> 4];
      out += kHex[byte & 0xf];
    } else {
      out += c;
    }
  }
  return out;
}
std::string quote_text(std::string_view text) {
  std::string out(1, '\'');
  out += printable(text);
  out += '\'';
  return out;
}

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
  throw InputError(source, "missing required column " + quote_text(name) + " (header: " + printable(header) + ")");
}

std::string CsvTable::where(Eigen::Index row) const {
  return line_where(source, lines[static_cast<std::size_t>(row)]);
}

std::string CsvTable::where(Eigen::Index row, Eigen::Index column) const {
  return where(row) + ": column " + quote_text(columns[static_cast<std::size_t>(column)]);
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
    // A NUL has no place in a text table (a binary file, or a corrupted one); it would also
    // cut every message that quotes the line.
    if (const std::size_t nul = raw.find('\0'); nul != std::string_view::npos)
      throw InputError(line_where(source, line_number),
                       "contains a NUL byte (at character " + std::to_string(nul + 1) + "): not a text CSV file");
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    const std::vector<std::string_view> fields = split(line);
    if (!have_header) {
      for (std::string_view f : fields) {
        if (f.empty()) throw InputError(line_where(source, line_number), "empty column name in the header");
        if (table.find(f))
          throw InputError(line_where(source, line_number), "column " + quote_text(f) + " appears twice in the header");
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
      const std::string where = line_where(source, line_number) + ": column " + quote_text(table.columns[c]);
      // from_chars reports a number that overflows or underflows a double as out of range.
      if (ec == std::errc::result_out_of_range && ptr == f.data() + f.size() && !f.empty())
        throw InputError(where, quote_text(field) + " is outside the range of a double");
      if (f.empty() || ec != std::errc() || ptr != f.data() + f.size())
        throw InputError(where, quote_text(field) + " is not a number");
      if (!std::isfinite(value)) throw InputError(where, quote_text(field) + " is not a finite number");
      if (std::fabs(value) > kMaxInputMagnitude)
        throw InputError(where, format_value(value) + " exceeds the largest accepted magnitude " +
                                    format_value(kMaxInputMagnitude));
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
