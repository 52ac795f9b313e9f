#pragma once
// Subcommand registration for the bigrasp CLI.
#include <CLI/CLI.hpp>
#include <functional>

namespace bigrasp::cli {

/// Exit codes shared by every subcommand.
enum ExitCode : int { kOk = 0, kFail = 1, kBadInput = 2 };

/// Collects the callback of the subcommand that was chosen on the command line.
class Registry {
 public:
  void Add(CLI::App* sub, std::function<int()> run) {
    sub->callback([this, run] { chosen_ = run; });
  }
  int Run() const { return chosen_ ? chosen_() : kBadInput; }

 private:
  std::function<int()> chosen_;
};

// One function per subcommand, defined in <name>_command.cc and called from
// RegisterCommands in main.cc.
void RegisterBatch(CLI::App& app, Registry& registry);
void RegisterBatchGenerate(CLI::App& app, Registry& registry);
void RegisterExportProblem(CLI::App& app, Registry& registry);
void RegisterHandInfo(CLI::App& app, Registry& registry);
void RegisterSolve(CLI::App& app, Registry& registry);
void RegisterSweep(CLI::App& app, Registry& registry);
void RegisterValidate(CLI::App& app, Registry& registry);
void RegisterView(CLI::App& app, Registry& registry);

}  // namespace bigrasp::cli
