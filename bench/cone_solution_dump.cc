// Link-time wrapper (-Wl,--wrap, see bench/CMakeLists.txt) around the cone
// solver's two entry points: every outermost solve's answer (status,
// iterations, message, objectives, residuals, x, s, y, z) is written in call
// order with hex floats, one line per solve, to the file named by $CONE_DUMP.
// Two builds' dumps of the same deterministic program are equal byte for byte
// exactly when every answer is bit-identical.

#include <cstdio>
#include <cstdlib>

#include "bigrasp/gfo/cone_program.h"

#if defined(__clang__)
#pragma clang diagnostic ignored "-Wreturn-type-c-linkage"
#endif

using bigrasp::gfo::ConeProgram;
using bigrasp::gfo::ConeProgramSolver;
using bigrasp::gfo::ConeSolverOptions;
using bigrasp::gfo::ConeSolverSummary;
using bigrasp::gfo::ConeWarmStart;

namespace {

int depth = 0;  // nested solves (SolveConeProgram calls Solve) are written once
long sequence = 0;

struct Nested {
  Nested() { ++depth; }
  ~Nested() { --depth; }
};

FILE* Output() {
  static FILE* const file = [] {
    const char* path = std::getenv("CONE_DUMP");
    return path != nullptr ? std::fopen(path, "w") : nullptr;
  }();
  return file;
}

void Write(FILE* f, const char* name, const Eigen::VectorXd& v) {
  std::fprintf(f, " %s[%ld]", name, static_cast<long>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) std::fprintf(f, " %a", v[i]);
}

void Write(const ConeSolverSummary& s) {
  FILE* f = Output();
  if (f == nullptr || depth > 0) return;
  std::fprintf(f, "%ld %s it=%d msg='%s' p=%a d=%a gap=%a rg=%a pr=%a dr=%a cr=%a", sequence++,
               ToString(s.status), s.iterations, s.message.c_str(), s.primal_objective,
               s.dual_objective, s.gap, s.relative_gap, s.primal_residual, s.dual_residual,
               s.certificate_residual);
  Write(f, "x", s.x);
  Write(f, "s", s.s);
  Write(f, "y", s.y);
  Write(f, "z", s.z);
  std::fputc('\n', f);
}

}  // namespace

// The mangled names of ConeProgramSolver::Solve and SolveConeProgram (Itanium ABI).
#define BIGRASP_SOLVE \
  _ZN7bigrasp3gfo17ConeProgramSolver5SolveERKNS0_11ConeProgramERKNS0_17ConeSolverOptionsERKNS0_13ConeWarmStartE
#define BIGRASP_SOLVE_CONE_PROGRAM \
  _ZN7bigrasp3gfo16SolveConeProgramERKNS0_11ConeProgramERKNS0_17ConeSolverOptionsERKNS0_13ConeWarmStartE
#define BIGRASP_CONCAT(a, b) a##b
#define BIGRASP_REAL(name) BIGRASP_CONCAT(__real_, name)
#define BIGRASP_WRAP(name) BIGRASP_CONCAT(__wrap_, name)

extern "C" {

// A member function takes `this` first.
ConeSolverSummary BIGRASP_REAL(BIGRASP_SOLVE)(ConeProgramSolver*, const ConeProgram&,
                                              const ConeSolverOptions&, const ConeWarmStart&);
ConeSolverSummary BIGRASP_REAL(BIGRASP_SOLVE_CONE_PROGRAM)(const ConeProgram&,
                                                           const ConeSolverOptions&,
                                                           const ConeWarmStart&);

ConeSolverSummary BIGRASP_WRAP(BIGRASP_SOLVE)(ConeProgramSolver* solver, const ConeProgram& program,
                                              const ConeSolverOptions& options,
                                              const ConeWarmStart& warm_start) {
  ConeSolverSummary summary;
  {
    Nested nested;
    summary = BIGRASP_REAL(BIGRASP_SOLVE)(solver, program, options, warm_start);
  }
  Write(summary);
  return summary;
}

ConeSolverSummary BIGRASP_WRAP(BIGRASP_SOLVE_CONE_PROGRAM)(const ConeProgram& program,
                                                           const ConeSolverOptions& options,
                                                           const ConeWarmStart& warm_start) {
  ConeSolverSummary summary;
  {
    Nested nested;
    summary = BIGRASP_REAL(BIGRASP_SOLVE_CONE_PROGRAM)(program, options, warm_start);
  }
  Write(summary);
  return summary;
}

}  // extern "C"
