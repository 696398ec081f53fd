// sjacert: certification and design of RISE-type SJA tracking controllers.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "cli/common.hpp"
#include "model/input_error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"sjacert - certify and design RISE-type tracking controllers for aircraft flown by "
               "synthetic jet actuator arrays"};
  app.require_subcommand(1);
  sjacert::cli::register_presets(app);
  sjacert::cli::register_show_config(app);
  sjacert::cli::register_simulate(app);
  sjacert::cli::register_montecarlo(app);
  sjacert::cli::register_analyze(app);
  sjacert::cli::register_certify(app);
  sjacert::cli::register_envelope(app);
  sjacert::cli::register_design(app);
  sjacert::cli::register_identify(app);
  sjacert::cli::register_bench_data(app);
  try {
    app.parse(argc, argv);
  } catch (const sjacert::cli::CommandExit& e) {
    return e.code;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "sjacert: %s\n", e.what());
    return 2;
  } catch (const sjacert::InputError& e) {
    std::fprintf(stderr, "sjacert: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sjacert: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
