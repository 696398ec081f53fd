// sjacert identify | bench-data
#include <cstdio>
#include <filesystem>
#include <optional>

#include <fmt/format.h>

#include "analysis/bench_data_generator.hpp"
#include "analysis/bench_identification.hpp"
#include "analysis/flight_identification.hpp"
#include "analysis/identified_box.hpp"
#include "cli/common.hpp"
#include "model/bench_data.hpp"
#include "model/enum_names.hpp"
#include "model/flight_log.hpp"
#include "model/input_error.hpp"
#include "reports/identification_report.hpp"

namespace sjacert::cli {

namespace {

/// Exit code for output that cannot be written (disk full, permissions).
constexpr int kExitCannotWrite = 3;

struct IdentifyOptions {
  ScenarioOptions scenario;
  std::string bench, flight;
  std::optional<std::string> loss;
  std::optional<double> loss_scale, level, variance_ratio, segment;
  std::optional<std::string> theta2, gust_scale;
  std::string box_out, out;
  bool json = false;
};

struct BenchDataCliOptions {
  ScenarioOptions scenario;
  std::optional<long long> seed;
  std::optional<double> noise, voltage_noise, outliers;
  std::optional<int> points;
  std::string out;
};

template <NamedEnum E>
E parse_enum(const std::string& option, const std::string& text, const char* what) {
  if (auto v = enum_from_string<E>(text)) return *v;
  throw InputError(option, fmt::format("unknown {} '{}' (expected {})", what, text, enum_choices<E>()));
}

/// Writes `files` into `directory` all or none; a failure is one line on stderr and exit 3.
void write_or_exit(const std::string& option, const std::string& directory, const OutputFiles& files) {
  try {
    write_outputs(directory, files);
  } catch (const InputError& e) {
    std::fprintf(stderr, "sjacert: %s: %s\n", option.c_str(), e.what());
    throw CommandExit{kExitCannotWrite};
  }
}

/// (directory, file name) of a file path given to an option.
std::pair<std::string, std::string> split_path(const std::string& option, const std::string& path) {
  const std::filesystem::path p(path);
  if (p.filename().empty() || std::filesystem::is_directory(p))
    throw InputError(option, "'" + path + "' is a directory, expected a file name");
  const std::string dir = p.parent_path().string();
  return {dir.empty() ? "." : dir, p.filename().string()};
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
  cmd->add_option("--loss", o->loss, "Robust loss of the bench fit: none, huber or cauchy (default none)");
  cmd->add_option("--loss-scale", o->loss_scale, "Scale of the robust loss in deg (default: from the data, see README)");
  cmd->add_option("--level", o->level, "Confidence level of the intervals (default 0.95)");
  cmd->add_option("--variance-ratio", o->variance_ratio,
                  "Bench errors in variables: sigma_v^2/sigma_u^2 (default 0: v exact)");
  cmd->add_option("--theta2", o->theta2, "Flight: fit theta2, or hold it at the scenario's theta2_hat (fit|hold)");
  cmd->add_option("--gust-scale", o->gust_scale, "Flight: hold the gust amplitude at the scenario's, or fit a scale (hold|fit)");
  cmd->add_option("--segment", o->segment, "Flight: output-error segment length in s (default: from the plant)");
  cmd->add_option("--box-out", o->box_out, "Write the identified box as a TOML fragment for --config");
  cmd->add_option("--out", o->out, "Directory for identification.json and the SVG figures");
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the table");
  cmd->callback([o] {
    if (o->bench.empty() == o->flight.empty())
      throw InputError("--bench/--flight", "give exactly one data file: --bench FILE or --flight FILE");
    const bool bench = !o->bench.empty();
    reject_unless(bench, "--loss", o->loss.has_value(), "only for --bench (the flight fit has no robust loss)");
    reject_unless(bench, "--loss-scale", o->loss_scale.has_value(), "only for --bench");
    reject_unless(bench, "--variance-ratio", o->variance_ratio.has_value(), "only for --bench");
    reject_unless(!bench, "--theta2", o->theta2.has_value(), "only for --flight");
    reject_unless(!bench, "--gust-scale", o->gust_scale.has_value(), "only for --flight");
    reject_unless(!bench, "--segment", o->segment.has_value(), "only for --flight");
    if (o->box_out.empty() == false) split_path("--box-out", o->box_out);
    const Scenario s = load_scenario(o->scenario);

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
      if (!o->out.empty()) figures = bench_identification_figures(r, data);
      command = "identify --bench " + o->bench;
    } else {
      FlightIdentificationOptions fo;
      if (o->level) fo.level = *o->level;
      if (o->theta2) fo.theta2 = parse_enum<FitChoice>("--theta2", *o->theta2, "choice");
      if (o->gust_scale) fo.gust_scale = parse_enum<FitChoice>("--gust-scale", *o->gust_scale, "choice");
      if (o->segment) {
        if (!(*o->segment > 0.0)) throw InputError("--segment", fmt::format("{:g} must be positive", *o->segment));
        fo.segment_duration = *o->segment;
      }
      const FlightLog log = load_flight_csv(o->flight, s.n(), s.m());
      r = identify_flight(s, log, fo);
      if (!o->out.empty()) figures = flight_identification_figures(r, s);
      command = "identify --flight " + o->flight;
    }

    nlohmann::json json = identification_json(r);
    std::optional<IdentifiedBox> box;
    if (!o->box_out.empty()) {
      box = identified_box(r, s, command);
      json["box"] = {{"file", o->box_out}, {"status", box->status}, {"message", box->message}, {"source", box->source}};
    }
    const bool box_written = box && box->status == BoxStatus::Formed;
    if (box_written) {
      const auto [dir, name] = split_path("--box-out", o->box_out);
      write_or_exit("--box-out " + o->box_out, dir, {{name, identified_box_toml(*box)}});
    }
    if (!o->out.empty()) {
      OutputFiles files{{"identification.json", json.dump(2) + "\n"}};
      for (auto& f : figures) files.push_back(std::move(f));
      try {
        write_outputs(o->out, files);
      } catch (const InputError& e) {
        // All or nothing: the box written above goes too.
        if (box_written) std::filesystem::remove(o->box_out);
        std::fprintf(stderr, "sjacert: --out %s: %s\n", o->out.c_str(), e.what());
        throw CommandExit{kExitCannotWrite};
      }
    }
    if (o->json) {
      fmt::print("{}\n", json.dump(2));
    } else {
      fmt::print("{}", identification_text(r));
      if (box) fmt::print("\nbox: {}{}\n", box->message, box_written ? " -> " + o->box_out : " (nothing written)");
    }
    if (!r.identifiable() || (box && !box_written)) throw CommandExit{1};
  });
}

void register_bench_data(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench-data", "Synthetic bench data (array,v,u) from the scenario's true theta");
  auto o = std::make_shared<BenchDataCliOptions>();
  add_scenario_options(*cmd, o->scenario);
  cmd->add_option("--seed", o->seed, "Seed; array j draws from (seed, j) only (default 1)");
  cmd->add_option("--noise", o->noise, "Standard deviation of the deflection noise, deg (default 0.1)");
  cmd->add_option("--voltage-noise", o->voltage_noise, "Standard deviation of the voltage noise (default 0)");
  cmd->add_option("--outliers", o->outliers, "Fraction of samples per array with a gross error (default 0)");
  cmd->add_option("--points", o->points, "Samples per array (default 20)");
  cmd->add_option("--out", o->out, "The CSV file to write")->required();
  cmd->callback([o] {
    const auto [dir, name] = split_path("--out", o->out);
    const Scenario s = load_scenario(o->scenario);
    BenchDataOptions bo;
    if (o->seed) {
      if (*o->seed < 0) throw InputError("--seed", "must be non-negative");
      bo.seed = static_cast<std::uint64_t>(*o->seed);
    }
    if (o->noise) bo.noise = *o->noise;
    if (o->voltage_noise) bo.voltage_noise = *o->voltage_noise;
    if (o->outliers) bo.outlier_fraction = *o->outliers;
    if (o->points) bo.points = *o->points;
    const BenchData data = generate_bench_data(s, bo);
    write_or_exit("--out " + o->out, dir, {{name, bench_data_csv(data)}});
    fmt::print("{}: {} arrays x {} samples from the true theta of {} (seed {}, noise {:g} deg, voltage noise {:g}, "
               "outliers {:g})\n",
               o->out, s.m(), bo.points, s.source, bo.seed, bo.noise, bo.voltage_noise, bo.outlier_fraction);
  });
}

}  // namespace sjacert::cli
