// sjacert: certification and design of RISE-type SJA tracking controllers.
#include <cstdio>
#include <exception>
#include <new>

#include <CLI/CLI.hpp>

#include "cli/common.hpp"
#include "model/input_error.hpp"
#include "reports/version.hpp"

int main(int argc, char** argv) {
  namespace cli = sjacert::cli;
  CLI::App app{"sjacert - certify and design RISE-type tracking controllers for aircraft flown by "
               "synthetic jet actuator arrays"};
  app.set_version_flag("--version", std::string(sjacert::version_line()));
  app.require_subcommand(1);
  cli::register_presets(app);
  cli::register_show_config(app);
  cli::register_simulate(app);
  cli::register_montecarlo(app);
  cli::register_analyze(app);
  cli::register_certify(app);
  cli::register_envelope(app);
  cli::register_design(app);
  cli::register_identify(app);
  cli::register_bench_data(app);
  cli::register_region(app);
  cli::register_optimize(app);
  cli::register_review(app);
  try {
    app.parse(argc, argv);
  } catch (const cli::CommandExit& e) {
    return e.code;
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "sjacert: %s\n", e.what());
    return cli::kBadInput;
  } catch (const sjacert::InputError& e) {
    std::fprintf(stderr, "sjacert: %s\n", e.what());
    return cli::kBadInput;
  } catch (const cli::OutputError& e) {
    std::fprintf(stderr, "sjacert: cannot write output: %s\n", e.what());
    return cli::kCannotWrite;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "sjacert: internal error: out of memory\n");
    return cli::kInternalError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sjacert: internal error: %s\n", e.what());
    return cli::kInternalError;
  }
  return cli::kSuccess;
}
