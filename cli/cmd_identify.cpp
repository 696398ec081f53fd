// sjacert identify | bench-data
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <random>

#include <fmt/format.h>

#include "analysis/identification/bench_data_generator.hpp"
#include "analysis/identification/bench_identification.hpp"
#include "analysis/identification/flight_identification.hpp"
#include "analysis/identification/identified_box.hpp"
#include "cli/common.hpp"
#include "model/bench_data.hpp"
#include "model/enum_names.hpp"
#include "model/flight_log.hpp"
#include "model/input_error.hpp"
#include "reports/identification_report.hpp"
#include "solvers/distributed.hpp"

namespace sjacert::cli {

namespace {

struct IdentifyOptions {
  ScenarioOptions scenario;
  std::string bench, flight;
  std::optional<std::string> loss;
  std::optional<double> loss_scale, level, variance_ratio;
  std::optional<std::string> theta2, gust_scale;
  std::string box_out;
  OutputOptions out;
  bool json = false;
};

struct BenchDataCliOptions {
  ScenarioOptions scenario;
  std::optional<std::uint64_t> seed;
  std::optional<double> noise, voltage_noise, outliers;
  std::optional<int> points;
  std::string out;
};

template <NamedEnum E>
E parse_enum(const std::string& option, const std::string& text, const char* what) {
  if (auto v = enum_from_string<E>(text)) return *v;
  throw InputError(option, fmt::format("unknown {} '{}' (expected {})", what, text, enum_choices<E>()));
}

/// One output file written whole or not at all: the content goes to a temporary sibling that
/// is renamed over `path` by commit(); a FileOutput not committed removes its temporary file.
/// (The directory counterpart is write_outputs.)  Failures throw OutputError (exit 3).  Under
/// MPI only rank 0 writes, as write_outputs (the other ranks' FileOutput does nothing).
class FileOutput {
 public:
  FileOutput(const std::string& option, const std::string& path, const std::string& content)
      : option_(option), path_(path), active_(process_rank() == 0) {
    if (!active_) return;
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path parent = path_.parent_path();
    if (!parent.empty()) {
      fs::create_directories(parent, ec);
      if (ec) throw OutputError(fmt::format("{} {}: cannot create the directory: {}", option_, path, ec.message()));
    }
    std::random_device rd;
    tmp_ = path_.parent_path() / fmt::format(".{}.partial-{:08x}", path_.filename().string(), rd());
    std::ofstream out(tmp_, std::ios::binary);
    out << content;
    out.close();
    if (!out) {
      const std::string why = std::strerror(errno);
      fs::remove(tmp_, ec);
      throw OutputError(fmt::format("{} {}: cannot write: {}", option_, path, why));
    }
  }
  FileOutput(const FileOutput&) = delete;
  FileOutput& operator=(const FileOutput&) = delete;
  ~FileOutput() {
    std::error_code ec;
    if (active_ && !committed_) std::filesystem::remove(tmp_, ec);
  }
  void commit() {
    if (!active_) return;
    std::error_code ec;
    std::filesystem::rename(tmp_, path_, ec);
    if (ec) throw OutputError(fmt::format("{} {}: cannot rename into place: {}", option_, path_.string(), ec.message()));
    committed_ = true;
  }

 private:
  std::string option_;
  std::filesystem::path path_, tmp_;
  bool active_;
  bool committed_ = false;
};

/// A file path given to an option must name a file, not a directory.
void check_file_path(const std::string& option, const std::string& path) {
  const std::filesystem::path p(path);
  std::error_code ec;
  if (p.filename().empty() || std::filesystem::is_directory(p, ec))
    throw InputError(option, "'" + path + "' is a directory, expected a file name");
}

void reject_unless(bool allowed, const char* option, bool given, const char* reason) {
  if (given && !allowed) throw InputError(option, reason);
}

}  // namespace

void register_identify(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "identify", "Identify theta1, theta2 of every SJA array from bench data or a flight log, with intervals");
  auto o = std::make_shared<IdentifyOptions>();
  add_scenario_options(*cmd, o->scenario);
  cmd->add_option("--bench", o->bench, "Bench CSV: header array,v,u[,weight]");
  cmd->add_option("--flight", o->flight, "Flight log CSV: columns t, x1..xn, v1..vm (as simulate --out writes)");
  cmd->add_option("--loss", o->loss, fmt::format("Robust loss of the bench fit: {} (default {})", enum_choices<RobustLoss>(),
                              to_string(BenchIdentificationOptions{}.loss)));
  cmd->add_option("--loss-scale", o->loss_scale, "Scale of the robust loss in deg (default: from the data, see README)")
      ->check(kFinite);
  cmd->add_option("--level", o->level, fmt::format("Confidence level of the intervals (default {:g})", BenchIdentificationOptions{}.level))->check(kFinite);
  cmd->add_option("--variance-ratio", o->variance_ratio,
                  "Bench errors in variables: sigma_v^2/sigma_u^2 (default 0: v exact)")
      ->check(kFinite);
  cmd->add_option("--theta2", o->theta2, "Flight: fit theta2, or hold it at the scenario's theta2_hat (fit|hold)");
  cmd->add_option("--gust-scale", o->gust_scale, "Flight: hold the gust amplitude at the scenario's, or fit a scale (hold|fit)");
  cmd->add_option("--box-out", o->box_out, "Write the identified box as a TOML fragment for --config");
  add_output_options(*cmd, o->out, "identification.json and the SVG figures");
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the table");
  name_option_flags(*cmd, {{"level", "--level"}, {"loss_scale", "--loss-scale"}, {"variance_ratio", "--variance-ratio"}, {"gust_scale", "--gust-scale"}});
  cmd->callback([o] {
    if (o->bench.empty() == o->flight.empty())
      throw InputError("--bench/--flight", "give exactly one data file: --bench FILE or --flight FILE");
    const bool bench = !o->bench.empty();
    reject_unless(bench, "--loss", o->loss.has_value(), "only for --bench (the flight fit has no robust loss)");
    reject_unless(bench, "--loss-scale", o->loss_scale.has_value(), "only for --bench");
    reject_unless(bench, "--variance-ratio", o->variance_ratio.has_value(), "only for --bench");
    reject_unless(!bench, "--theta2", o->theta2.has_value(), "only for --flight");
    reject_unless(!bench, "--gust-scale", o->gust_scale.has_value(), "only for --flight");
    if (!o->box_out.empty()) check_file_path("--box-out", o->box_out);
    check_output_target(o->out);
    const Configuration configuration = load_configuration(o->scenario);
    const Scenario& s = configuration.scenario;

    IdentificationResult r;
    Figures figures;
    std::string command;
    if (bench) {
      BenchIdentificationOptions bo;
      if (o->loss) bo.loss = parse_enum<RobustLoss>("--loss", *o->loss, "loss");
      if (o->loss_scale) {
        if (bo.loss == RobustLoss::None) throw InputError("--loss-scale", "needs --loss huber or --loss cauchy");
        if (!(*o->loss_scale > 0.0)) throw InputError("--loss-scale", fmt::format("{:g} must be positive", *o->loss_scale));
        bo.loss_scale = *o->loss_scale;
      }
      if (o->level) bo.level = *o->level;
      if (o->variance_ratio) {
        if (!(*o->variance_ratio > 0.0))
          throw InputError("--variance-ratio", fmt::format("{:g} must be positive", *o->variance_ratio));
        bo.variance_ratio = *o->variance_ratio;
      }
      const BenchData data = load_bench_csv(o->bench, s.m());
      r = identify_bench(data, bo);
      if (o->out.requested()) figures = bench_identification_figures(r, data);
      command = "identify --bench " + o->bench;
    } else {
      FlightIdentificationOptions fo;
      // The log is integrated no coarser than the scenario's simulation step, within its budget.
      fo.max_step = configuration.run.simulation.step;
      fo.max_steps = configuration.run.simulation.max_steps;
      if (o->level) fo.level = *o->level;
      if (o->theta2) fo.theta2 = parse_enum<FitChoice>("--theta2", *o->theta2, "choice");
      if (o->gust_scale) fo.gust_scale = parse_enum<FitChoice>("--gust-scale", *o->gust_scale, "choice");
      const FlightLog log = load_flight_csv(o->flight, s.n(), s.m());
      r = identify_flight(s, log, fo);
      if (o->out.requested()) figures = flight_identification_figures(r, s);
      command = "identify --flight " + o->flight;
    }

    nlohmann::json json = identification_json(r);
    std::optional<IdentifiedBox> box;
    if (!o->box_out.empty()) {
      box = identified_box(r, s, command);
      json["box"] = {{"file", o->box_out}, {"status", box->status}, {"message", box->message}, {"source", box->uncertainty.source}};
    }
    // All or nothing: the box is staged, the directory written, and only then the box renamed
    // into place (a failure of either leaves neither).
    const bool box_written = box && box->status == BoxStatus::Formed;
    std::optional<FileOutput> box_file;
    if (box_written) box_file.emplace("--box-out", o->box_out, identified_box_toml(*box));
    if (o->out.requested()) {
      OutputFiles files{{"identification.json", json_text(json) + "\n"}};
      for (auto& f : figures) files.push_back(std::move(f));
      write_outputs(o->out, files);
    }
    if (box_file) box_file->commit();
    if (o->json) {
      fmt::print("{}\n", json_text(json));
    } else {
      fmt::print("{}", identification_text(r));
      if (box) fmt::print("\nbox: {}{}\n", box->message, box_written ? " -> " + o->box_out : " (nothing written)");
    }
    if (!r.identifiable() || (box && !box_written)) throw CommandExit{kNegativeVerdict};
  });
}

void register_bench_data(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench-data", "Synthetic bench data (array,v,u) from the scenario's true theta");
  auto o = std::make_shared<BenchDataCliOptions>();
  add_scenario_options(*cmd, o->scenario);
  cmd->add_option("--seed", o->seed, fmt::format("Seed; array j draws from (seed, j) only (default {})", BenchDataOptions{}.seed))
      ->check(seed_range());
  cmd->add_option("--noise", o->noise, fmt::format("Standard deviation of the deflection noise, deg (default {:g})", BenchDataOptions{}.noise))->check(kFinite);
  cmd->add_option("--voltage-noise", o->voltage_noise, fmt::format("Standard deviation of the voltage noise (default {:g})", BenchDataOptions{}.voltage_noise))
      ->check(kFinite);
  cmd->add_option("--outliers", o->outliers, fmt::format("Fraction of samples per array with a gross error of +{:g} theta2 (default {:g})",
                              BenchDataOptions{}.outlier_offset, BenchDataOptions{}.outlier_fraction))
      ->check(kFinite);
  cmd->add_option("--points", o->points, fmt::format("Samples per array (default {})", BenchDataOptions{}.points))
      ->check(integer_in(1, std::numeric_limits<int>::max()));
  cmd->add_option("--out", o->out, "The CSV file to write")->required();
  name_option_flags(*cmd, {{"points", "--points"}, {"noise", "--noise"}, {"voltage_noise", "--voltage-noise"}, {"outlier_fraction", "--outliers"}});
  cmd->callback([o] {
    check_file_path("--out", o->out);
    const Scenario s = load_configuration(o->scenario).scenario;
    BenchDataOptions bo;
    if (o->seed) bo.seed = *o->seed;
    if (o->noise) bo.noise = *o->noise;
    if (o->voltage_noise) bo.voltage_noise = *o->voltage_noise;
    if (o->outliers) bo.outlier_fraction = *o->outliers;
    if (o->points) bo.points = *o->points;
    {
      // The samples and their CSV text are held in memory until the file is written.
      const double lines = static_cast<double>(s.m()) * bo.points;
      WorkEstimate w;
      w.seconds = lines * kCsvLineSeconds;
      w.bytes = lines * (sizeof(BenchSample) + kCsvBytesPerBenchSample);
      w.what = fmt::format("{} arrays x {} samples", s.m(), bo.points);
      w.option = "--points";
      w.reduce = "fewer --points";
      check_work("bench-data", w);
    }
    const BenchData data = generate_bench_data(s, bo);
    FileOutput("--out", o->out, bench_data_csv(data)).commit();
    fmt::print("{}: {} arrays x {} samples from the true theta of {} (seed {}, noise {:g} deg, voltage noise {:g}, "
               "outliers {:g})\n",
               o->out, s.m(), bo.points, s.source, bo.seed, bo.noise, bo.voltage_noise, bo.outlier_fraction);
  });
}

}  // namespace sjacert::cli
