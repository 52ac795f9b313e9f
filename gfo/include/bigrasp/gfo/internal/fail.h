#pragma once
// Internal to bigrasp (gfo, physics and plugin share it): the one way an IsValid(std::string*)
// reports its first failed check.

#include <string>

namespace bigrasp::internal {

/// Stores `message` in `*why` (when `why` is not null) and returns false, so that a check reads
/// `if (bad) return Fail(why, "x must be positive");`.
inline bool Fail(std::string* why, const std::string& message) {
  if (why != nullptr) *why = message;
  return false;
}

}  // namespace bigrasp::internal
