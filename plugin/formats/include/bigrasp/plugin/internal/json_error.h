#pragma once
// Where a JSON text that nlohmann::json::parse rejected goes wrong: the field, the line and the
// column, for messages that name them. Shared by the readers of the problem JSON and of grasp
// sets.

#include <cstddef>
#include <string>

namespace bigrasp::plugin::internal {

struct JsonErrorSite {
  std::string field;       ///< e.g. "contacts[1].point[2]"; empty at the top level
  std::size_t line = 1;    ///< 1-based line of `text`
  std::size_t column = 0;  ///< byte column of the error in that line
  std::string reason;      ///< json's own message without its exception prefix and location
};

/// Re-reads `text` (which json::parse rejected with the message `what`) with the SAX parser to
/// find the byte where it failed and the field being read there. json::parse's own message has
/// a line only for syntax errors; a number beyond the double range ("1e400", out_of_range 406)
/// has none. The SAX parser is iterative, so deep nesting costs heap, not stack.
JsonErrorSite LocateJsonError(const std::string& text, const std::string& what);

}  // namespace bigrasp::plugin::internal
