// dptune: PSO tuning of a dynamic IDA-PBC dynamic-positioning controller.
#include <cstdio>
#include <exception>
#include <new>

#include "app/commands.hpp"
#include "common/logging.hpp"
#include "common/status.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "dptune: tunes ship dynamic-positioning (IDA-PBC) controller gains with particle swarm "
      "optimisation (Ryalat et al., 2020)."};
  app.require_subcommand(1);
  // Global options (--log-level) may also follow the subcommand: `dptune run --log-level debug`.
  app.fallthrough();
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, critical or off")
      ->capture_default_str();
  dptune::app::Action run;
  dptune::app::AddSimulateCommand(app, run);
  dptune::app::AddRunCommand(app, run);
  dptune::app::AddReportCommand(app, run);
#ifdef DPTUNE_WITH_DDS
  dptune::app::AddCoordinatorCommand(app, run);
  dptune::app::AddWorkerCommand(app, run);
  dptune::app::AddBestCommand(app, run);
  dptune::app::AddStatusCommand(app, run);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (!dptune::SetUpLogging(log_level)) {
    std::fprintf(stderr, "--log-level %s: unknown level\n", log_level.c_str());
    return 2;
  }
  // Nothing unexpected may end in a signal or an uncaught exception: exit 1 with what it was.
  try {
    return run ? run() : 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "dptune: out of memory\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dptune: internal error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "dptune: internal error (unknown exception)\n");
  }
  return 1;
}
