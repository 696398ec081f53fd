#pragma once
/// A flight log for the identification of the SJA parameters: time, plant state and the
/// voltage signals sent to the arrays.
///
/// CSV (model/csv_table.hpp) with the columns `t`, `x1`..`xn` and `v1`..`vm`, the names that
/// `sjacert simulate --out` writes (simulation.csv); every other column (x_m, e, u_d, u, f,
/// clipped, …) is ignored, so a real log needs only these.  t in s, strictly increasing;
/// v ≥ 1/kMaxInputMagnitude = 1e-12 (model (2) uses 1/v, and every number is capped at 1e12).
/// Errors are InputErrors naming the file and line (and column).

#include <string>
#include <vector>

#include <Eigen/Dense>

namespace sjacert {

struct FlightLog {
  std::string source;
  Eigen::VectorXd t;    ///< K sample times, s
  Eigen::MatrixXd x;    ///< K×n recorded plant state
  Eigen::MatrixXd v;    ///< K×m recorded voltage signals
  std::vector<int> lines;  ///< file line of each sample
};

struct CsvTable;

/// At least two samples: one interval of the plant (whether they determine anything is the
/// identification's finding, not an input error).
inline constexpr int kMinFlightSamples = 2;

/// Validates a parsed table for n states and m arrays.
FlightLog flight_log_from_table(const CsvTable& table, int states, int arrays);

/// Reads and validates a flight-log CSV file.
FlightLog load_flight_csv(const std::string& path, int states, int arrays);

}  // namespace sjacert
