// bigrasp: the command-line face of the library. Each subcommand lives in its
// own *_command.cc and registers itself here.
#include <CLI/CLI.hpp>
#include <iostream>

#include "cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app{
      "bigrasp: contact forces and joint torques for two multi-fingered hands holding one\n"
      "object (grasp force optimisation), validated in a Bullet multibody world.\n"
      "Units are SI throughout: m, kg, N, N m, s.",
      "bigrasp"};
  app.set_version_flag("--version", std::string("bigrasp ") + BIGRASP_VERSION);
  app.require_subcommand(1);
  app.footer(
      "Examples:\n"
      "  bigrasp solve examples/antipodal_pinch.json --cost l2\n"
      "Exit codes: 0 ok or pass, 1 fail, 2 bad input.");
  bigrasp::cli::Registry registry;
  bigrasp::cli::RegisterSolve(app, registry);
  bigrasp::cli::RegisterExportProblem(app, registry);
  bigrasp::cli::RegisterSweep(app, registry);
  bigrasp::cli::RegisterValidate(app, registry);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 uses exit code 0 for --help/--version; any real parse error is bad input (2).
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  return registry.Run();
}
