#include "model/bench_data.hpp"

#include <cmath>

#include <fmt/format.h>

#include "model/csv_table.hpp"
#include "model/input_error.hpp"
#include "model/validation.hpp"

namespace sjacert {

BenchData bench_data_from_table(const CsvTable& table, int arrays) {
  const Eigen::Index c_array = table.require("array"), c_v = table.require("v"), c_u = table.require("u");
  const std::optional<Eigen::Index> c_weight = table.find("weight");
  BenchData data;
  data.source = table.source;
  data.arrays.resize(static_cast<std::size_t>(arrays));
  for (Eigen::Index r = 0; r < table.rows(); ++r) {
    const double a = table.values(r, c_array);
    if (a != std::floor(a) || a < 1.0 || a > arrays)
      throw InputError(table.where(r, c_array),
                       fmt::format("{:g} is not an array index (an integer from 1 to {})", a, arrays));
    BenchSample s;
    s.v = table.values(r, c_v);
    s.u = table.values(r, c_u);
    s.line = table.lines[static_cast<std::size_t>(r)];
    if (!(s.v > 0.0))
      throw InputError(table.where(r, c_v), fmt::format("{:g} must be positive (model (2) needs v > 0)", s.v));
    if (s.v < 1.0 / kMaxInputMagnitude)
      throw InputError(table.where(r, c_v), fmt::format("{:g} is below {:g}: 1/v, the regressor of model (2), would "
                                                        "exceed the largest accepted magnitude {:g}",
                                                        s.v, 1.0 / kMaxInputMagnitude, kMaxInputMagnitude));
    if (c_weight) {
      s.weight = table.values(r, *c_weight);
      if (!(s.weight > 0.0)) throw InputError(table.where(r, *c_weight), fmt::format("{:g} must be positive", s.weight));
    }
    data.arrays[static_cast<std::size_t>(a) - 1].push_back(s);
  }
  for (std::size_t j = 0; j < data.arrays.size(); ++j) {
    const auto& samples = data.arrays[j];
    if (static_cast<int>(samples.size()) >= kMinBenchSamples) continue;
    std::string lines;
    for (const BenchSample& s : samples) lines += (lines.empty() ? "" : ", ") + std::to_string(s.line);
    throw InputError(table.source,
                     fmt::format("array {}: {} sample{}{}, at least {} are needed (two parameters and one "
                                 "degree of freedom for the residual variance)",
                                 j + 1, samples.size(), samples.size() == 1 ? "" : "s",
                                 lines.empty() ? "" : " (line " + lines + ")", kMinBenchSamples));
  }
  return data;
}

BenchData load_bench_csv(const std::string& path, int arrays) {
  return bench_data_from_table(read_csv_table(path), arrays);
}

std::string bench_data_csv(const BenchData& data) {
  std::string out = "array,v,u,weight\n";
  for (std::size_t j = 0; j < data.arrays.size(); ++j)
    for (const BenchSample& s : data.arrays[j])
      out += fmt::format("{},{:.17g},{:.17g},{:.17g}\n", j + 1, s.v, s.u, s.weight);
  return out;
}

}  // namespace sjacert
