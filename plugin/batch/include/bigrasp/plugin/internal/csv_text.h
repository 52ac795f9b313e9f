#pragma once
// Internal to bigrasp (the load sweep's and the grasp batch's CSV): how numbers and text fields
// are written.

#include <string>

namespace bigrasp::plugin::internal {

/// Shortest text that reads back to the same double; "nan" / "inf" / "-inf" otherwise.
std::string CsvNumber(double v);

/// `s` as a CSV field: quoted (quotes doubled) when it contains a comma, quote or newline.
std::string CsvField(const std::string& s);

}  // namespace bigrasp::plugin::internal
