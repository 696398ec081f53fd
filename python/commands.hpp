#pragma once
// Internal to python/: the module's commands, one function per command of the command line
// (python/commands_*.cpp), bound to Python names in python/module.cpp.
#include "support.hpp"

namespace sjacert::python {

struct SimulateOutput {
  std::string json;
  TimeSeries series;
  std::string warning;
};

struct IdentifyArguments {
  std::string bench, flight;
  std::optional<std::string> loss;
  std::optional<double> loss_scale, level, variance_ratio;
  std::optional<std::string> theta2, gust_scale;
  bool box = false;
};

SimulateOutput run_simulate(const Configuration& c, bool record, bool allow_unstable_step,
                            std::optional<std::int64_t> replay_case, std::optional<std::uint64_t> seed,
                            std::optional<double> deviation, const py::object& progress);

Output run_monte_carlo_command(const Configuration& c, std::optional<std::int64_t> cases,
                               std::optional<std::uint64_t> seed, std::optional<double> deviation, int threads,
                               bool allow_unstable_step, std::optional<double> target_pfail,
                               std::optional<double> confidence, bool figures, const py::object& progress);

Output run_analyze(const Configuration& c, const std::vector<double>& deviation, const std::vector<double>& theta1,
                   const std::vector<double>& theta2);

Output run_certify(const Configuration& c, std::optional<double> deviation, double tolerance, long max_boxes,
                   const py::object& progress);

Output run_envelope(const Configuration& c, std::optional<double> max_deviation, std::optional<int> steps,
                    std::optional<long> samples, std::optional<std::uint64_t> seed, bool simulate_levels,
                    std::optional<int> cases, int threads, bool allow_unstable_step, const py::object& progress);

Output run_design(const Configuration& c, bool orderings, bool allocation, bool validate, std::optional<int> cases,
                  std::optional<std::uint64_t> seed, std::optional<int> evaluations, int threads,
                  bool allow_unstable_step, const py::object& progress);

Output run_region(const Configuration& c, std::optional<std::tuple<double, double, int>> ks_scale,
                  std::optional<int> axis, std::optional<int> directions, std::optional<double> beta_margin,
                  const std::vector<double>& deviation, int threads, bool basin, const py::object& progress);

Output run_falsify(const Configuration& c, const std::string& measure, std::optional<int> budget,
                   std::optional<std::uint64_t> seed, std::optional<double> gust_factor,
                   std::optional<double> initial_error, std::optional<double> reference_factor,
                   bool allow_unstable_step);

Output run_optimize(const Configuration& c, std::optional<int> budget, std::optional<std::int64_t> train_cases,
                    std::optional<std::int64_t> validate_cases, std::optional<std::uint64_t> validate_seed,
                    std::optional<double> deviation, std::optional<std::string> algorithm, std::optional<std::uint64_t> seed, int threads,
                    bool allow_unstable_step, const py::object& progress);

Output run_identify(const Configuration& c, const IdentifyArguments& a);

Output run_review_command(const Configuration& c, bool quick, const std::vector<std::string>& skip, int threads,
                          bool files, bool allow_unstable_step, const py::object& progress);

}  // namespace sjacert::python
