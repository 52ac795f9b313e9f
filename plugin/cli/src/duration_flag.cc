#include "duration_flag.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace bigrasp::cli {

void ApplyDurationFlag(double duration_s, physics::ValidatorOptions* options) {
  if (duration_s == 0.0) return;
  constexpr double kMax = physics::ValidatorOptions::kMaxPhaseSeconds;
  if (!(std::isfinite(duration_s) && duration_s > 0 && duration_s <= kMax)) {
    std::ostringstream out;
    out << "--duration: must be in (0, " << kMax << "] s, got " << duration_s;
    throw std::invalid_argument(out.str());
  }
  options->hold_s = duration_s;
}

}  // namespace bigrasp::cli
