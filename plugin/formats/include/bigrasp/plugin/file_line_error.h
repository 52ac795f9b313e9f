#pragma once

#include <stdexcept>
#include <string>

namespace bigrasp::plugin {

/// Bad content at a place in a line-oriented input file (a scenario's YAML, a grasp set's JSON
/// Lines). what() is one line, "<file>:<line>: <field>: <what is wrong>", with control
/// characters of quoted input escaped; the line is left out when unknown (0) and the field when
/// the error is about the whole line or file.
class FileLineError : public std::runtime_error {
 public:
  FileLineError(const std::string& file, int line, const std::string& field,
                const std::string& message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }  ///< 1-based; 0 when unknown
  const std::string& field() const { return field_; }

 private:
  std::string file_;
  int line_ = 0;
  std::string field_;
};

}  // namespace bigrasp::plugin
