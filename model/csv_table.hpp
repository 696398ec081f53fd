#pragma once
/// Numeric tables read from CSV: one header row of column names, then rows of numbers.
///
/// Format: fields separated by commas, surrounding blanks ignored, no quoting; blank lines and
/// lines starting with '#' are skipped; CRLF line ends are accepted.  Numbers are parsed with
/// std::from_chars (independent of the locale) and must be finite and at most
/// kMaxInputMagnitude (1e12, the cap of configurations) in magnitude.  A NUL byte anywhere is
/// an error (a binary file).  Every error is an InputError naming the file and line, and the
/// column where there is one, in one printable line (control bytes quoted from the file are
/// written \xNN):
///     bench.csv:7: column 'v': 'abc' is not a number
///     bench.csv:8: column 'u': 1e+308 exceeds the largest accepted magnitude 1e+12
///     bench.csv:9: expected 3 fields (as in the header), got 4
///     bench.csv:10: contains a NUL byte (at character 5): not a text CSV file
///     bench.csv: missing required column 'u' (header: array, v)

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

namespace sjacert {

struct CsvTable {
  std::string source;                ///< file name, for messages
  std::vector<std::string> columns;  ///< header names
  Eigen::MatrixXd values;            ///< rows × columns
  std::vector<int> lines;            ///< file line (1-based) of each row

  Eigen::Index rows() const { return values.rows(); }
  /// Index of the column named `name`, if there is one.
  std::optional<Eigen::Index> find(std::string_view name) const;
  /// Index of the column named `name`; throws InputError naming the file when it is missing.
  Eigen::Index require(std::string_view name) const;
  /// "file:line" of a row and "file:line: column 'name'" of a cell, for messages.
  std::string where(Eigen::Index row) const;
  std::string where(Eigen::Index row, Eigen::Index column) const;
};

/// Parses CSV text; `source` names it in messages.
CsvTable parse_csv_table(std::string_view text, const std::string& source);

/// Reads and parses a CSV file.
CsvTable read_csv_table(const std::string& path);

}  // namespace sjacert
