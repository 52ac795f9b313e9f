#pragma once
// The robust-planning flags shared by validate, sweep and export-problem.
#include <CLI/CLI.hpp>
#include <string>

#include "bigrasp/plugin/scenario.h"

namespace bigrasp::cli {

/// --friction-margin and --min-normal-force: each overrides the scenario's solve key when given.
class PlanningFlags {
 public:
  void Register(CLI::App* sub);
  /// The flags that were given; throws std::invalid_argument naming the flag for a value out
  /// of range.
  plugin::PlanningOverride Override() const;

 private:
  CLI::Option* margin_option_ = nullptr;
  double margin_ = 0.0;
  CLI::Option* min_force_option_ = nullptr;
  double min_force_N_ = 0.0;
};

}  // namespace bigrasp::cli
