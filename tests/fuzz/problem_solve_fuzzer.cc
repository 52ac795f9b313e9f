// libFuzzer target: the GFO problem JSON parser followed by the exact solver.
//
// Contract checked: bytes that are not a valid problem are rejected with
// plugin::JsonInputError (any other exception escaping is a defect and aborts
// the run); a valid problem is solved by gfo::Solve (exact, linf) without
// throwing, crashing or running past its iteration cap. ASan/UBSan catch memory
// and undefined-behaviour errors on either path.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/plugin/problem_json.h"

namespace {

// Small enough that one input solves in milliseconds, large enough that the
// interior-point method converges on the seed problems (they take 10-30 iterations).
constexpr int kMaxIterations = 60;
// Larger problems only slow the fuzzer down without reaching new parser code.
constexpr std::size_t kMaxInputBytes = 64 * 1024;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > kMaxInputBytes) return -1;  // reject: not added to the corpus
  const std::string text(reinterpret_cast<const char*>(data), size);
  bigrasp::gfo::GraspProblem problem;
  try {
    problem = bigrasp::plugin::ParseProblemJson(text, "fuzz.json");
  } catch (const bigrasp::plugin::JsonInputError&) {
    return 0;  // rejected with the documented error type: fine
  }
  bigrasp::gfo::SolveOptions options;
  options.method = bigrasp::gfo::Method::kExact;
  options.cost = bigrasp::gfo::Cost::kLinf;
  options.max_iterations = kMaxIterations;
  std::string why;
  if (!options.IsValid(&why)) std::abort();
  const bigrasp::gfo::GraspSolution solution = bigrasp::gfo::Solve(problem, options);
  // The iteration cap is a hard limit; the capacity solve has its own.
  if (solution.iterations > kMaxIterations) {
    std::fprintf(stderr, "solver ran %d iterations, cap %d\n", solution.iterations, kMaxIterations);
    std::abort();
  }
  // The answer must be writable (NaN/Inf become null) for any status.
  (void)bigrasp::plugin::WriteAnswerJson(problem, solution);
  return 0;
}
