#pragma once
// Internal to bigrasp (gfo and physics share it): the Parse<Enum> functions read the names that
// ToString(Enum) writes, so each name is spelt once.

#include <initializer_list>
#include <string>

namespace bigrasp::internal {

/// Sets *value to the member of `values` whose ToString (found by argument-dependent lookup in
/// the enum's namespace) equals `name` and returns true, or returns false and leaves *value.
template <typename Enum>
bool ParseByName(const std::string& name, std::initializer_list<Enum> values, Enum* value) {
  for (const Enum v : values) {
    if (name == ToString(v)) {
      *value = v;
      return true;
    }
  }
  return false;
}

}  // namespace bigrasp::internal
