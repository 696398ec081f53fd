// sjacert: certification and design of RISE-type SJA tracking controllers.
#include <cstdio>
#include <exception>
#include <new>

#include <CLI/CLI.hpp>

#include "cli/common.hpp"
#include "cli/numbers.hpp"
#include "cli/usage.hpp"
#include "model/input_error.hpp"
#include "solvers/distributed.hpp"
#include "reports/version.hpp"

namespace {

/// Under MPI, rank 0 alone speaks: the other ranks compute the same result in lockstep and
/// their standard output goes nowhere.  An error that every rank meets alike (bad input,
/// a negative verdict, a RankFailure) ends every rank with the same code and only rank 0
/// reports it; any other error on one rank ends the whole run at once (the others would wait
/// for it in a collective).
int finish(int code, const char* what, bool collective) {
  const bool root = sjacert::process_rank() == 0;
  if (what && (root || !collective)) {
    if (root) std::fprintf(stderr, "sjacert: %s\n", what);
    else std::fprintf(stderr, "sjacert (rank %d of %d): %s\n", sjacert::process_rank(), sjacert::process_count(), what);
  }
  if (!collective) sjacert::abort_process_group(code);
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = sjacert::cli;
  cli::handle_interrupts();  // before MPI or any worker starts a thread: they inherit the blocked signals
  sjacert::ProcessGroupSession processes(&argc, &argv);
  if (sjacert::process_rank() != 0 && !std::freopen("/dev/null", "w", stdout)) return cli::kCannotWrite;
  CLI::App app{"sjacert - certify and design RISE-type tracking controllers for aircraft flown by "
               "synthetic jet actuator arrays"};
  app.set_version_flag("--version", std::string(sjacert::version_line()));
  app.require_subcommand(1);
  cli::register_commands(app);
  if (const auto code = cli::handle_command_word(app, argc, argv)) return *code;
  // Parsing and input checks are the same on every rank: their errors are collective.
  try {
    app.parse(argc, argv);
  } catch (const cli::CommandExit& e) {
    return e.code;
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    return sjacert::process_rank() == 0 ? app.exit(e) : cli::kSuccess;
  } catch (const CLI::ParseError& e) {
    return finish(cli::kBadInput, cli::parse_error_message(app, e).c_str(), true);
  } catch (const sjacert::InputError& e) {
    // A library option refused: named by the flag that set it.
    const auto commands = app.get_subcommands();
    const std::string what = commands.empty() ? std::string(e.what()) : cli::flag_message(*commands.front(), e);
    return finish(cli::kBadInput, what.c_str(), true);
  } catch (const sjacert::RankFailure& e) {
    const bool input = e.kind() == sjacert::RankFailureKind::BadInput;
    const std::string what = input ? e.what() : std::string("internal error: ") + e.what();
    return finish(input ? cli::kBadInput : cli::kInternalError, what.c_str(), true);
  } catch (const cli::OutputError& e) {
    const std::string what = std::string("cannot write output: ") + e.what();
    return finish(cli::kCannotWrite, what.c_str(), false);
  } catch (const std::bad_alloc&) {
    return finish(cli::kInternalError, "internal error: out of memory", false);
  } catch (const std::exception& e) {
    const std::string what = std::string("internal error: ") + e.what();
    return finish(cli::kInternalError, what.c_str(), false);
  }
  return cli::kSuccess;
}
