#include "model/flight_log.hpp"

#include <fmt/format.h>

#include "model/csv_table.hpp"
#include "model/input_error.hpp"
#include "model/validation.hpp"

namespace sjacert {

FlightLog flight_log_from_table(const CsvTable& table, int states, int arrays) {
  const Eigen::Index c_t = table.require("t");
  std::vector<Eigen::Index> c_x, c_v;
  for (int i = 1; i <= states; ++i) c_x.push_back(table.require(fmt::format("x{}", i)));
  for (int j = 1; j <= arrays; ++j) c_v.push_back(table.require(fmt::format("v{}", j)));
  const Eigen::Index K = table.rows();
  if (K < kMinFlightSamples)
    throw InputError(table.source, fmt::format("{} sample{}, at least {} are needed", K, K == 1 ? "" : "s",
                                               kMinFlightSamples));
  FlightLog log;
  log.source = table.source;
  log.t.resize(K);
  log.x.resize(K, states);
  log.v.resize(K, arrays);
  log.lines = table.lines;
  for (Eigen::Index k = 0; k < K; ++k) {
    log.t(k) = table.values(k, c_t);
    if (k > 0 && !(log.t(k) > log.t(k - 1)))
      throw InputError(table.where(k, c_t), fmt::format("t = {:.17g} does not increase (previous sample {:.17g})",
                                                        log.t(k), log.t(k - 1)));
    for (int i = 0; i < states; ++i) log.x(k, i) = table.values(k, c_x[static_cast<std::size_t>(i)]);
    for (int j = 0; j < arrays; ++j) {
      const Eigen::Index c = c_v[static_cast<std::size_t>(j)];
      log.v(k, j) = table.values(k, c);
      if (!(log.v(k, j) > 0.0))
        throw InputError(table.where(k, c), fmt::format("{:g} must be positive (model (2) needs v > 0)", log.v(k, j)));
      if (log.v(k, j) < 1.0 / kMaxInputMagnitude)
        throw InputError(table.where(k, c), fmt::format("{:g} is below {:g}: 1/v, the input of model (2), would exceed "
                                                        "the largest accepted magnitude {:g}",
                                                        log.v(k, j), 1.0 / kMaxInputMagnitude, kMaxInputMagnitude));
    }
  }
  return log;
}

FlightLog load_flight_csv(const std::string& path, int states, int arrays) {
  return flight_log_from_table(read_csv_table(path), states, arrays);
}

}  // namespace sjacert
