#include "planning_flags.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace bigrasp::cli {

void PlanningFlags::Register(CLI::App* sub) {
  const physics::PlanningOptions nominal;
  std::ostringstream margin_help;
  margin_help << "plan every contact force inside the cone of mu (1 - M), M in [0, 1) "
                 "(dimensionless; default "
              << nominal.friction_margin << "); overrides solve.friction_margin";
  margin_option_ = sub->add_option("--friction-margin", margin_, margin_help.str());
  std::ostringstream force_help;
  force_help << "plan every contact to press with at least F newtons (>= 0; default "
             << nominal.min_normal_force_N << "); overrides solve.min_normal_force_n";
  min_force_option_ = sub->add_option("--min-normal-force", min_force_N_, force_help.str());
}

plugin::PlanningOverride PlanningFlags::Override() const {
  plugin::PlanningOverride given;
  if (margin_option_ != nullptr && margin_option_->count() > 0) {
    if (!(margin_ >= 0.0 && margin_ < 1.0)) {
      std::ostringstream out;
      out << "--friction-margin: must be in [0, 1), got " << margin_;
      throw std::invalid_argument(out.str());
    }
    given.friction_margin = margin_;
  }
  if (min_force_option_ != nullptr && min_force_option_->count() > 0) {
    if (!(std::isfinite(min_force_N_) && min_force_N_ >= 0.0)) {
      std::ostringstream out;
      out << "--min-normal-force: must be finite and >= 0 N, got " << min_force_N_;
      throw std::invalid_argument(out.str());
    }
    given.min_normal_force_N = min_force_N_;
  }
  return given;
}

}  // namespace bigrasp::cli
