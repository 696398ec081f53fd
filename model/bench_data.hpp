#pragma once
/// Bench measurements of the SJA arrays: voltage v against virtual deflection u, the data that
/// model (2), u = θ2 − θ1/v, is fitted to.
///
/// CSV (model/csv_table.hpp) with header `array,v,u` and an optional `weight` column, columns in
/// any order, other columns ignored, any number of rows per array in any order:
///   array   index 1..m of the SJA array (an integer)
///   v       voltage signal, ≥ 1e-12 (the scenario's units of v; 1/v is capped as every number)
///   u       measured virtual deflection, deg
///   weight  relative weight > 0 (inverse relative variance of u), default 1
/// Bad data is an InputError naming the file and line: a non-number, a non-positive v or
/// weight, an array index outside 1..m, and an array with fewer than kMinBenchSamples samples.

#include <string>
#include <vector>

namespace sjacert {

/// Two parameters per array and one degree of freedom for the residual variance.
inline constexpr int kMinBenchSamples = 3;

struct BenchSample {
  double v = 0.0;
  double u = 0.0;
  double weight = 1.0;
  int line = 0;  ///< line in the source file (0 for generated data)
};

struct BenchData {
  std::string source;                            ///< file name, for messages and reports
  std::vector<std::vector<BenchSample>> arrays;  ///< arrays[j]: the samples of array j + 1
};

struct CsvTable;

/// Validates a parsed table against m arrays.
BenchData bench_data_from_table(const CsvTable& table, int arrays);

/// Reads and validates a bench CSV file for m arrays.
BenchData load_bench_csv(const std::string& path, int arrays);

/// The data as CSV (header `array,v,u,weight`, full precision); load_bench_csv reads it back.
std::string bench_data_csv(const BenchData& data);

}  // namespace sjacert
