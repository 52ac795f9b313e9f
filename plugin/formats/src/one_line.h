#pragma once

#include <string>

namespace bigrasp::plugin::internal {

// Error messages are one line (the CLI prints one line on stderr), but they quote input: a
// scalar or key with a newline, or a parser's "unknown escape character: <newline>". Control
// characters are written as \n, \r, \t or \xNN.
std::string OneLine(const std::string& text);

}  // namespace bigrasp::plugin::internal
