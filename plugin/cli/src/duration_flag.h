#pragma once
// --duration, shared by validate and view.
#include "bigrasp/physics/validator.h"

namespace bigrasp::cli {

/// Sets options->hold_s to `duration_s` (s) when the flag was given (0: not given). Checked here,
/// before ValidatorOptions::IsValid, so that the message names the flag: throws
/// std::invalid_argument unless 0 < duration_s <= ValidatorOptions::kMaxPhaseSeconds.
void ApplyDurationFlag(double duration_s, physics::ValidatorOptions* options);

}  // namespace bigrasp::cli
