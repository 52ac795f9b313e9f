// libFuzzer target: the scenario YAML parser (parse only, no grasp set-up, no
// simulation).
//
// Contract checked: any text is either a Scenario or a plugin::ScenarioError
// with a one-line message; any other exception escaping (a YAML::Exception from
// an unchecked conversion, std::out_of_range, ...) is a defect and aborts the
// run. Relative paths resolve against configs/ so that seeds can name the real
// assets (the parser only checks that they exist).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bigrasp/plugin/scenario.h"

namespace {
constexpr std::size_t kMaxInputBytes = 32 * 1024;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > kMaxInputBytes) return -1;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const bigrasp::plugin::Scenario scenario =
        bigrasp::plugin::ParseScenario(text, "fuzz.yaml", BIGRASP_SOURCE_DIR "/configs");
    (void)scenario;
  } catch (const bigrasp::plugin::ScenarioError& e) {
    const std::string message = e.what();
    if (message.find('\n') != std::string::npos) {
      std::fprintf(stderr, "multi-line ScenarioError: %s\n", e.what());
      std::abort();
    }
  }
  return 0;
}
