#include "bigrasp/plugin/file_line_error.h"

#include <sstream>

#include "one_line.h"

namespace bigrasp::plugin {
namespace {

std::string FormatMessage(const std::string& file, int line, const std::string& field,
                          const std::string& message) {
  std::ostringstream out;
  out << file;
  if (line > 0) out << ":" << line;
  out << ": ";
  if (!field.empty()) out << field << ": ";
  out << message;
  return internal::OneLine(out.str());
}

}  // namespace

FileLineError::FileLineError(const std::string& file, int line, const std::string& field,
                             const std::string& message)
    : std::runtime_error(FormatMessage(file, line, field, message)),
      file_(file),
      line_(line),
      field_(field) {}

}  // namespace bigrasp::plugin
