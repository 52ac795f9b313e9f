// bigrasp: the command-line face of the library. Each subcommand lives in its
// own *_command.cc and registers itself here.
#include <CLI/CLI.hpp>
#include <iostream>
#include <string>

#include "commands.h"

int main(int argc, char** argv) {
  CLI::App app{
      "bigrasp: contact forces and joint torques for two multi-fingered hands holding one\n"
      "object (grasp force optimisation), validated in a Bullet multibody world.\n"
      "Units are SI throughout: m, kg, N, N m, s.",
      "bigrasp"};
  app.set_version_flag("--version", std::string("bigrasp ") + BIGRASP_VERSION);
  app.require_subcommand(1);
  app.footer(
      "Examples (bigrasp SUBCOMMAND --help for more):\n"
      "  bigrasp solve examples/antipodal_pinch.json --cost l2\n"
      "  bigrasp export-problem configs/rugby_symmetric.yaml --out rugby.json\n"
      "  bigrasp validate configs/ --jobs 2\n"
      "  bigrasp sweep configs/rugby_symmetric.yaml --steps 10 --increment-kg 0.1 --csv s.csv\n"
      "  bigrasp batch configs/rugby_symmetric.yaml grasps.jsonl --csv grasps.csv --jobs 2\n"
      "  bigrasp hand-info assets/hands/right_hand.urdf\n"
      "  bigrasp view configs/rugby_symmetric.yaml --out grasp.html\n"
      "Exit codes: 0 ok or pass, 1 fail, 2 bad input.");
  bigrasp::cli::Registry registry;
  bigrasp::cli::RegisterSolve(app, registry);
  bigrasp::cli::RegisterExportProblem(app, registry);
  bigrasp::cli::RegisterSweep(app, registry);
  bigrasp::cli::RegisterValidate(app, registry);
  bigrasp::cli::RegisterBatch(app, registry);
  bigrasp::cli::RegisterBatchGenerate(app, registry);
  bigrasp::cli::RegisterHandInfo(app, registry);
  bigrasp::cli::RegisterView(app, registry);
  // A first argument that is neither an option nor a subcommand is an unknown command;
  // CLI11 would only say that a subcommand is required.
  if (argc > 1 && argv[1][0] == '-') {
    const std::string flag = argv[1];
    if (flag != "-h" && flag != "--help" && flag != "--version") {
      std::cerr << "bigrasp: unknown option '" << flag << "' (see bigrasp --help)\n";
      return bigrasp::cli::kBadInput;
    }
  } else if (argc > 1) {
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands({})) known = known || sub->check_name(argv[1]);
    if (!known) {
      std::cerr << "bigrasp: unknown command '" << argv[1] << "' (see bigrasp --help)\n";
      return bigrasp::cli::kBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0; print them as CLI11 does. Any
    // real parse error is bad input: one line, exit code 2.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "bigrasp: " << e.what() << "\n";
    return bigrasp::cli::kBadInput;
  }
  return registry.Run();
}
