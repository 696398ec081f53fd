// sjacert._core: the library's commands as Python functions (no mathematics here).
//
// Each function wires the library exactly as the command of the same name does (cli/cmd_*.cpp)
// and returns the JSON document that the command's --json prints, as text; the Python package
// (python/sjacert/__init__.py) turns it into result objects and NumPy arrays.  Output files
// are returned as (relative path, content) pairs for the package to write.
#include "commands.hpp"

PYBIND11_MODULE(_core, m) {
  using namespace sjacert;
  using namespace sjacert::python;
  m.doc() = "sjacert's C++ library (use the sjacert package, not this module)";
  m.attr("version") = std::string(kVersion);
  m.attr("commit") = std::string(kGitCommit);

  static py::exception<InputError> bad_input(m, "BadInput", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      bad_input(e.what());
    } catch (const RankFailure& e) {
      if (e.kind() == RankFailureKind::BadInput) bad_input(e.what());
      else PyErr_SetString(PyExc_RuntimeError, (std::string("internal error: ") + e.what()).c_str());
    }
  });

  m.def("presets", [] {
    std::vector<std::pair<std::string, std::string>> out;
    for (const PresetInfo& p : preset_list()) out.emplace_back(p.name, p.description);
    return out;
  });
  m.def("preset_layer", [](const std::string& name) {
    const ConfigurationText t = preset_layer(name);
    return std::make_pair(t.text, t.source);
  });
  m.def("file_layer", [](const std::string& path) {
    const ConfigurationText t = read_configuration_file(path);
    return std::make_pair(t.text, t.source);
  });

  py::class_<Configuration>(m, "Configuration")
      .def(py::init(&load), py::arg("layers"))
      .def("to_toml", [](const Configuration& c) { return configuration_to_toml(c); })
      .def_property_readonly("warnings", [](const Configuration& c) { return c.warnings; })
      .def_property_readonly("name", [](const Configuration& c) { return c.scenario.name; })
      .def_property_readonly("description", [](const Configuration& c) { return c.scenario.description; })
      .def_property_readonly("source", [](const Configuration& c) { return c.scenario.source; })
      .def_property_readonly("n", [](const Configuration& c) { return c.scenario.n(); })
      .def_property_readonly("m", [](const Configuration& c) { return c.scenario.m(); })
      .def_property_readonly("A", [](const Configuration& c) { return c.scenario.A; })
      .def_property_readonly("B", [](const Configuration& c) { return c.scenario.B; })
      .def_property_readonly("B_hat", [](const Configuration& c) { return c.scenario.B_hat; })
      .def_property_readonly("theta1_hat", [](const Configuration& c) { return c.scenario.theta_hat.theta1; })
      .def_property_readonly("theta2_hat", [](const Configuration& c) { return c.scenario.theta_hat.theta2; })
      .def_property_readonly("theta1_true", [](const Configuration& c) { return c.scenario.theta_true.theta1; })
      .def_property_readonly("theta2_true", [](const Configuration& c) { return c.scenario.theta_true.theta2; })
      .def_property_readonly("k_s", [](const Configuration& c) { return c.scenario.gains.k_s; })
      .def_property_readonly("beta", [](const Configuration& c) { return c.scenario.gains.beta; })
      .def_property_readonly("gamma", [](const Configuration& c) { return c.scenario.gains.gamma; })
      .def_property_readonly("theta1_deviation_minus", [](const Configuration& c) { return c.scenario.uncertainty.theta1.minus; })
      .def_property_readonly("theta1_deviation_plus", [](const Configuration& c) { return c.scenario.uncertainty.theta1.plus; })
      .def_property_readonly("theta2_deviation_minus", [](const Configuration& c) { return c.scenario.uncertainty.theta2.minus; })
      .def_property_readonly("theta2_deviation_plus", [](const Configuration& c) { return c.scenario.uncertainty.theta2.plus; })
      .def_property_readonly("x0", [](const Configuration& c) { return c.scenario.x0; })
      .def_property_readonly("xm0", [](const Configuration& c) { return c.scenario.xm0; });

  m.def(
      "simulate",
      [](const Configuration& c, bool record, bool allow_unstable_step, std::optional<std::int64_t> replay_case,
         std::optional<std::uint64_t> seed, std::optional<double> deviation, const py::object& progress) {
        SimulateOutput r = run_simulate(c, record, allow_unstable_step, replay_case, seed, deviation, progress);
        const TimeSeries& s = r.series;
        py::dict series;
        series["t"] = s.t;
        series["x"] = s.x;
        series["xm"] = s.xm;
        series["e"] = s.e;
        series["u_d"] = s.u_d;
        series["u"] = s.u;
        series["v"] = s.v;
        series["f"] = s.f;
        series["clipped"] = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic>(s.clipped);
        return py::make_tuple(r.json, series, r.warning);
      },
      py::arg("configuration"), py::arg("record"), py::arg("allow_unstable_step"), py::arg("case"), py::arg("seed"),
      py::arg("deviation"), py::arg("progress"));
  auto output = [](const Output& o) {
    py::list files;
    for (const auto& [name, content] : o.files) files.append(py::make_tuple(name, py::bytes(content)));
    return py::make_tuple(o.json, files);
  };
  m.def(
      "monte_carlo",
      [output](const Configuration& c, std::optional<std::int64_t> cases, std::optional<std::uint64_t> seed,
               std::optional<double> deviation, int threads, bool allow_unstable_step,
               std::optional<double> target_pfail, std::optional<double> confidence, bool figures,
               const py::object& progress) {
        return output(run_monte_carlo_command(c, cases, seed, deviation, threads, allow_unstable_step, target_pfail,
                                              confidence, figures, progress));
      },
      py::arg("configuration"), py::arg("cases"), py::arg("seed"), py::arg("deviation"), py::arg("threads"),
      py::arg("allow_unstable_step"), py::arg("target_pfail"), py::arg("confidence"), py::arg("figures"),
      py::arg("progress"));
  m.def(
      "analyze",
      [output](const Configuration& c, const std::vector<double>& deviation, const std::vector<double>& theta1,
               const std::vector<double>& theta2) { return output(run_analyze(c, deviation, theta1, theta2)); },
      py::arg("configuration"), py::arg("deviation"), py::arg("theta1"), py::arg("theta2"));
  m.def(
      "certify",
      [output](const Configuration& c, std::optional<double> deviation, double tolerance, long max_boxes,
               const py::object& progress) { return output(run_certify(c, deviation, tolerance, max_boxes, progress)); },
      py::arg("configuration"), py::arg("deviation"), py::arg("tolerance"), py::arg("max_boxes"), py::arg("progress"));
  m.def(
      "envelope",
      [output](const Configuration& c, std::optional<double> max_deviation, std::optional<int> steps,
               std::optional<long> samples, std::optional<std::uint64_t> seed, bool simulate_levels,
               std::optional<int> cases, int threads, bool allow_unstable_step, const py::object& progress) {
        return output(run_envelope(c, max_deviation, steps, samples, seed, simulate_levels, cases, threads,
                                   allow_unstable_step, progress));
      },
      py::arg("configuration"), py::arg("max_deviation"), py::arg("steps"), py::arg("samples"), py::arg("seed"),
      py::arg("simulate"), py::arg("cases"), py::arg("threads"), py::arg("allow_unstable_step"), py::arg("progress"));
  m.def(
      "design",
      [output](const Configuration& c, bool orderings, bool allocation, bool validate, std::optional<int> cases,
               std::optional<std::uint64_t> seed, std::optional<int> evaluations, int threads, bool allow_unstable_step,
               const py::object& progress) {
        return output(run_design(c, orderings, allocation, validate, cases, seed, evaluations, threads,
                                 allow_unstable_step, progress));
      },
      py::arg("configuration"), py::arg("orderings"), py::arg("allocation"), py::arg("validate"), py::arg("cases"),
      py::arg("seed"), py::arg("evaluations"), py::arg("threads"), py::arg("allow_unstable_step"), py::arg("progress"));
  m.def(
      "region",
      [output](const Configuration& c, std::optional<std::tuple<double, double, int>> ks_scale, std::optional<int> axis,
               std::optional<int> directions, std::optional<double> beta_margin, const std::vector<double>& deviation,
               int threads, bool basin, const py::object& progress) {
        return output(run_region(c, ks_scale, axis, directions, beta_margin, deviation, threads, basin, progress));
      },
      py::arg("configuration"), py::arg("ks_scale"), py::arg("axis"), py::arg("directions"), py::arg("beta_margin"),
      py::arg("deviation"), py::arg("threads"), py::arg("basin"), py::arg("progress"));
  m.def(
      "optimize",
      [output](const Configuration& c, std::optional<int> budget, std::optional<std::int64_t> train_cases,
               std::optional<std::int64_t> validate_cases, std::optional<std::uint64_t> validate_seed,
               std::optional<double> deviation, std::optional<std::string> algorithm,
               std::optional<std::uint64_t> seed, int threads,
               bool allow_unstable_step, const py::object& progress) {
        return output(run_optimize(c, budget, train_cases, validate_cases, validate_seed, deviation, algorithm, seed,
                                   threads, allow_unstable_step, progress));
      },
      py::arg("configuration"), py::arg("budget"), py::arg("train_cases"), py::arg("validate_cases"),
      py::arg("validate_seed"), py::arg("deviation"), py::arg("algorithm"), py::arg("seed"), py::arg("threads"), py::arg("allow_unstable_step"), py::arg("progress"));
  m.def(
      "margins",
      [output](const Configuration& c, std::optional<int> frequencies) {
        LoopMarginsOptions lo;
        if (frequencies) lo.frequencies = *frequencies;
        lo.validate();
        return output(run_released<Output>(
            [c, lo](Progress&) { return Output{json_text(margins_json(c.scenario, loop_margins(c.scenario, lo))), {}}; },
            py::none()));
      },
      py::arg("configuration"), py::arg("frequencies"));
  m.def(
      "robustness",
      [output](const Configuration& c, std::optional<std::int64_t> cases, std::optional<double> period_limit,
               std::optional<double> delay_limit, std::optional<int> bisections, int threads) {
        if (threads < 0) throw InputError("threads", fmt::format("{} is negative (0: every core)", threads));
        SampledRobustnessOptions ro;
        ro.monte_carlo = monte_carlo_options(c.run);
        ro.monte_carlo.threads = threads;
        if (cases) ro.cases = *cases;
        if (period_limit) ro.period_limit = *period_limit;
        if (delay_limit) ro.delay_limit = *delay_limit;
        if (bisections) ro.bisections = *bisections;
        ro.validate(c.scenario);
        return output(run_released<Output>(
            [c, ro](Progress&) { return Output{json_text(robustness_json(c.scenario, sampled_robustness(c.scenario, ro))), {}}; },
            py::none()));
      },
      py::arg("configuration"), py::arg("cases"), py::arg("period_limit"), py::arg("delay_limit"),
      py::arg("bisections"), py::arg("threads"));
  m.def(
      "falsify",
      [output](const Configuration& c, const std::string& measure, std::optional<int> budget,
               std::optional<std::uint64_t> seed, std::optional<double> gust_factor, std::optional<double> initial_error,
               std::optional<double> reference_factor, bool allow_unstable_step) {
        return output(
            run_falsify(c, measure, budget, seed, gust_factor, initial_error, reference_factor, allow_unstable_step));
      },
      py::arg("configuration"), py::arg("measure"), py::arg("budget"), py::arg("seed"), py::arg("gust_factor"),
      py::arg("initial_error"), py::arg("reference_factor"), py::arg("allow_unstable_step"));
  m.def(
      "identify",
      [output](const Configuration& c, const std::string& bench, const std::string& flight,
               std::optional<std::string> loss, std::optional<double> loss_scale, std::optional<double> level,
               std::optional<double> variance_ratio, std::optional<std::string> theta2,
               std::optional<std::string> gust_scale, bool box) {
        return output(run_identify(c, {bench, flight, loss, loss_scale, level, variance_ratio, theta2, gust_scale, box}));
      },
      py::arg("configuration"), py::arg("bench"), py::arg("flight"), py::arg("loss"), py::arg("loss_scale"),
      py::arg("level"), py::arg("variance_ratio"), py::arg("theta2"), py::arg("gust_scale"), py::arg("box"));
  m.def(
      "review",
      [output](const Configuration& c, bool quick, const std::vector<std::string>& skip, int threads, bool files,
               bool allow_unstable_step, const py::object& progress) {
        return output(run_review_command(c, quick, skip, threads, files, allow_unstable_step, progress));
      },
      py::arg("configuration"), py::arg("quick"), py::arg("skip"), py::arg("threads"), py::arg("files"),
      py::arg("allow_unstable_step"), py::arg("progress"));
}
