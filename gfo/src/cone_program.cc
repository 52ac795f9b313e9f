#include "bigrasp/gfo/cone_program.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace bigrasp::gfo {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kB = kMaxConeBlockSize;
// Iterative refinement stops at this residual relative to 1 + |rhs|: two decades below the
// 1e-9 stopping tolerances (ECOS's LINSYSACC is 1e-14). Measured on the 16 benchmark problems
// and the 10,000-problem stress test: 1e-11 needs fewer second passes than 1e-12 (3 % of the
// solve time) with the same iterations, and the worst wrench residual stays near 1e-11 |w_e|.
constexpr double kRefinementTolerance = 1e-11;

bool Fail(std::string* why, const std::string& message) {
  if (why != nullptr) *why = message;
  return false;
}

// Layout of K = R+^l x Q^{q_1} x ...: offsets of the cones in an m-vector.
struct ConeLayout {
  int l = 0;
  std::vector<int> offset;  // first row of each cone
  std::vector<int> size;
  int m = 0;
  int degree() const { return l + static_cast<int>(size.size()); }
};

ConeLayout MakeLayout(int num_linear, const std::vector<int>& cone_sizes) {
  ConeLayout c;
  c.l = num_linear;
  c.size = cone_sizes;
  int o = num_linear;
  for (int q : cone_sizes) {
    c.offset.push_back(o);
    o += q;
  }
  c.m = o;
  return c;
}

// (u0 - |u1|)(u0 + |u1|): u'Ju computed without cancellation.
double SocDet(const double* u, int q) {
  double n2 = 0;
  for (int i = 1; i < q; ++i) n2 += u[i] * u[i];
  const double n = std::sqrt(n2);
  return (u[0] - n) * (u[0] + n);
}

double MinEigen(const Eigen::VectorXd& u, const ConeLayout& K) {
  double e = kInf;
  for (int i = 0; i < K.l; ++i) e = std::min(e, u[i]);
  for (size_t j = 0; j < K.size.size(); ++j) {
    const int o = K.offset[j], q = K.size[j];
    e = std::min(e, u[o] - u.segment(o + 1, q - 1).norm());
  }
  return e;
}

void AddIdentity(double a, Eigen::VectorXd* u, const ConeLayout& K) {
  for (int i = 0; i < K.l; ++i) (*u)[i] += a;
  for (int o : K.offset) (*u)[o] += a;
}

// Largest step alpha with u + alpha d in K for u in int K (Vandenberghe 2010,
// sec. on step length; the SOC part maps u to a multiple of e first), for many
// directions d from the same point u (the scaled point lambda of one iteration):
// the parts that depend on u only are computed once, in Reset.
class StepLength {
 public:
  // Returns false when u is not in int K.
  bool Reset(const Eigen::VectorXd& u, const ConeLayout& K) {
    K_ = &K;
    inv_.resize(K.l);
    for (int i = 0; i < K.l; ++i) {
      if (!(u[i] > 0)) return false;
      inv_[i] = 1.0 / u[i];
    }
    ubar_.resize(K.m);
    w_.resize(K.size.size());
    winv_.resize(K.size.size());
    c1_.resize(K.size.size());
    for (size_t j = 0; j < K.size.size(); ++j) {
      const int o = K.offset[j], q = K.size[j];
      const double det = SocDet(&u[o], q);
      if (!(det > 0)) return false;
      w_[j] = std::sqrt(det);
      winv_[j] = 1.0 / w_[j];
      for (int i = 0; i < q; ++i) ubar_[o + i] = u[o + i] * winv_[j];
      c1_[j] = 1.0 / (1.0 + ubar_[o]);
    }
    return true;
  }
  // Largest alpha with u + alpha d in K (+inf when d is a direction of K): the
  // reciprocal of the largest rate at which a piece of K is left (-d_i / u_i
  // for a linear row), so one division per call.
  double Max(const Eigen::VectorXd& d) const {
    const ConeLayout& K = *K_;
    double rate = 0;
    for (int i = 0; i < K.l; ++i) rate = std::max(rate, -d[i] * inv_[i]);
    for (size_t j = 0; j < K.size.size(); ++j) {
      const int o = K.offset[j], q = K.size[j];
      const double w = w_[j], ub0 = ubar_[o];
      double dot = 0;
      for (int i = 1; i < q; ++i) dot += ubar_[o + i] * d[o + i];
      const double rho0 = (ub0 * d[o] - dot) * winv_[j];
      const double coef = (d[o] + w * rho0) * c1_[j];
      double r2 = 0;
      for (int i = 1; i < q; ++i) {
        const double r = d[o + i] - coef * ubar_[o + i];
        r2 += r * r;
      }
      rate = std::max(rate, std::sqrt(r2) * winv_[j] - rho0);
    }
    return rate > 0 ? 1.0 / rate : kInf;
  }
  // 1 / u_i for the linear rows.
  const double* linear_reciprocals() const { return inv_.data(); }

 private:
  const ConeLayout* K_ = nullptr;
  std::vector<double> inv_, ubar_, w_, winv_, c1_;
};

double MaxStep(const Eigen::VectorXd& u, const Eigen::VectorXd& d, const ConeLayout& K) {
  StepLength step;
  return step.Reset(u, K) ? step.Max(d) : 0.0;
}

// w = u o v (Jordan product).
void ConeProduct(const Eigen::VectorXd& u, const Eigen::VectorXd& v, const ConeLayout& K,
                 Eigen::VectorXd* w) {
  for (int i = 0; i < K.l; ++i) (*w)[i] = u[i] * v[i];
  for (size_t j = 0; j < K.size.size(); ++j) {
    const int o = K.offset[j], q = K.size[j];
    double dot = 0;
    for (int i = 0; i < q; ++i) dot += u[o + i] * v[o + i];
    for (int i = 1; i < q; ++i) (*w)[o + i] = u[o] * v[o + i] + v[o] * u[o + i];
    (*w)[o] = dot;
  }
}

// x = lambda \ v, i.e. lambda o x = v, for lambda in int K. lin_inv: the
// reciprocals of lambda's linear entries (StepLength has them), so that those
// rows multiply.
void ConeDivide(const Eigen::VectorXd& lambda, const double* lin_inv, const Eigen::VectorXd& v,
                const ConeLayout& K, Eigen::VectorXd* x) {
  for (int i = 0; i < K.l; ++i) (*x)[i] = v[i] * lin_inv[i];
  for (size_t j = 0; j < K.size.size(); ++j) {
    const int o = K.offset[j], q = K.size[j];
    const double det = SocDet(&lambda[o], q);
    double dot = 0;
    for (int i = 1; i < q; ++i) dot += lambda[o + i] * v[o + i];
    const double x0 = (lambda[o] * v[o] - dot) / det;
    (*x)[o] = x0;
    for (int i = 1; i < q; ++i) (*x)[o + i] = (v[o + i] - x0 * lambda[o + i]) / lambda[o];
  }
}

constexpr int kRc = kMaxConeBlockSize + kMaxConeGlobals;  // columns of a block's R
constexpr int kLockstep = 4;                              // blocks factored together (FactorBlocks)

// Solves R11' u = r in place (R11 = leading nb x nb of R), strided r. dinv:
// the reciprocals of R's diagonal (a multiplication has a third of a
// division's latency, and these short solves are chains of them).
void SolveR11T(const double* R, const double* dinv, int nb, double* r, int stride) {
  for (int i = 0; i < nb; ++i) {
    double v = r[i * stride];
    for (int k = 0; k < i; ++k) v -= R[k * kRc + i] * r[k * stride];
    r[i * stride] = v * dinv[i];
  }
}

// Solves R11 x = r in place.
void SolveR11(const double* R, const double* dinv, int nb, double* r) {
  for (int i = nb - 1; i >= 0; --i) {
    double v = r[i];
    for (int k = i + 1; k < nb; ++k) v -= R[i * kRc + k] * r[k];
    r[i] = v * dinv[i];
  }
}

// sum_i a[i] b[i] through Eigen's vectorised dot product (packets of the
// instruction set, several partial sums): a single running sum would be a chain
// of dependent scalar additions.
inline double Dot(const double* a, const double* b, int len) {
  using ConstMap = Eigen::Map<const Eigen::VectorXd>;
  return ConstMap(a, len).dot(ConstMap(b, len));
}

// R (nc x nc, row-major, stride kRc, upper triangular, positive diagonal) of
// the QR factorisation of the column-major rows x nc matrix M (overwritten):
// R'R = M'M. Householder reflections: one square root per column, where adding
// the rows one by one with Givens rotations takes one (and two divisions) per
// row and column; the two R agree to rounding.
void HouseholderR(double* M, int rows, int nc, double* R) {
  for (int j = 0; j < nc; ++j) {
    double* a = M + static_cast<size_t>(j) * rows;
    const double norm = std::sqrt(Dot(a + j, a + j, rows - j));
    // H = I - v v' / (norm (norm + |a_j|)) with v = a + sign(a_j) norm e_j maps a to -sign(a_j)
    // norm e_j.
    const double sgn = a[j] >= 0 ? 1.0 : -1.0;
    const double diag = -sgn * norm;
    if (norm > 0) {
      const double vj = a[j] + sgn * norm;
      const double inv = 1.0 / (norm * (norm + std::abs(a[j])));
      for (int k = j + 1; k < nc; ++k) {
        double* b = M + static_cast<size_t>(k) * rows;
        const double dot = vj * b[j] + Dot(a + j + 1, b + j + 1, rows - j - 1);
        const double f = dot * inv;
        b[j] -= f * vj;
        for (int i = j + 1; i < rows; ++i) b[i] -= f * a[i];
      }
    }
    // Row j of R, with its sign flipped so that R_jj = norm >= 0.
    const double flip = diag < 0 ? -1.0 : 1.0;
    for (int c = 0; c < j; ++c) R[j * kRc + c] = 0.0;
    R[j * kRc + j] = flip * diag;
    for (int k = j + 1; k < nc; ++k) R[j * kRc + k] = flip * M[static_cast<size_t>(k) * rows + j];
  }
}

// HouseholderR for NM matrices of compile-time shape ROWS x NC, in lockstep:
// the same reflections on whole columns (the reflector's entries above its
// pivot are zero, so the sums and updates may run over every row), which Eigen
// unrolls into vector instructions. Several blocks at once: each column's
// square root and division wait on the column before, and the other blocks'
// work fills that wait. The caller pads each M with zero rows to an even ROWS; zero
// rows leave R unchanged.
template <int NC, int ROWS, int NM>
void HouseholderFixed(double* const* Ms, double* const* Rs) {
  using Column = Eigen::Matrix<double, ROWS, 1>;
  using Block = Eigen::Map<Eigen::Matrix<double, ROWS, NC>>;
  for (int j = 0; j < NC; ++j) {
    Column v[NM];
    double norm[NM], aj[NM], diag[NM];
    for (int q = 0; q < NM; ++q) {
      v[q] = Block(Ms[q]).col(j);
      for (int i = 0; i < j; ++i) v[q][i] = 0.0;
      norm[q] = v[q].norm();
      aj[q] = v[q][j];
      const double sgn = aj[q] >= 0 ? 1.0 : -1.0;
      diag[q] = -sgn * norm[q];
      v[q][j] += sgn * norm[q];
    }
    for (int q = 0; q < NM; ++q) {
      Block A(Ms[q]);
      if (norm[q] > 0) {
        const double inv = 1.0 / (norm[q] * (norm[q] + std::abs(aj[q])));
        for (int k = j + 1; k < NC; ++k) A.col(k) -= (v[q].dot(A.col(k)) * inv) * v[q];
      }
      double* R = Rs[q];
      const double flip = diag[q] < 0 ? -1.0 : 1.0;
      for (int c = 0; c < j; ++c) R[j * kRc + c] = 0.0;
      R[j * kRc + j] = flip * diag[q];
      for (int k = j + 1; k < NC; ++k) R[j * kRc + k] = flip * A(j, k);
    }
  }
}

// HouseholderFixed for the even row counts ROWS .. 24 of a stacked block (for
// linf, up to 20 rows of the block's own: ten joints), from 8 up; false for
// other counts (the caller uses HouseholderR).
template <int NC, int NM, int ROWS = 8>
bool HouseholderFixedRows(double* const* Ms, int rows, double* const* Rs) {
  if (rows == ROWS) {
    HouseholderFixed<NC, ROWS, NM>(Ms, Rs);
    return true;
  }
  if constexpr (ROWS < 24) return HouseholderFixedRows<NC, NM, ROWS + 2>(Ms, rows, Rs);
  return false;
}

// LU with partial pivoting of the small Schur complement on (globals, y) (a
// few rows): plain loops, where a general library LU spends more on its
// blocking and dispatch than on the arithmetic at this size. A zero pivot
// gives a non-finite solution, which the callers reject.
class SmallLu {
 public:
  void Compute(const Eigen::MatrixXd& S) {
    n_ = static_cast<int>(S.rows());
    lu_.resize(static_cast<size_t>(n_) * n_);
    perm_.resize(n_);
    dinv_.resize(n_);
    for (int i = 0; i < n_; ++i) {
      perm_[i] = i;
      for (int j = 0; j < n_; ++j) lu_[i * n_ + j] = S(i, j);
    }
    for (int k = 0; k < n_; ++k) {
      int piv = k;
      for (int i = k + 1; i < n_; ++i)
        if (std::abs(lu_[i * n_ + k]) > std::abs(lu_[piv * n_ + k])) piv = i;
      if (piv != k) {
        for (int j = 0; j < n_; ++j) std::swap(lu_[k * n_ + j], lu_[piv * n_ + j]);
        std::swap(perm_[k], perm_[piv]);
      }
      // The reciprocal once: multiplications instead of a division per row
      // (a zero pivot gives inf, and a non-finite solution).
      const double dinv = 1.0 / lu_[k * n_ + k];
      dinv_[k] = dinv;
      for (int i = k + 1; i < n_; ++i) {
        const double l = lu_[i * n_ + k] * dinv;
        lu_[i * n_ + k] = l;
        for (int j = k + 1; j < n_; ++j) lu_[i * n_ + j] -= l * lu_[k * n_ + j];
      }
    }
  }
  // x = S^-1 b (x and b may not alias).
  void Solve(const double* b, double* x) const {
    for (int i = 0; i < n_; ++i) {
      double v = b[perm_[i]];
      for (int j = 0; j < i; ++j) v -= lu_[i * n_ + j] * x[j];
      x[i] = v;
    }
    for (int i = n_ - 1; i >= 0; --i) {
      double v = x[i];
      for (int j = i + 1; j < n_; ++j) v -= lu_[i * n_ + j] * x[j];
      x[i] = v * dinv_[i];
    }
  }

 private:
  int n_ = 0;
  std::vector<double> lu_;    // row-major: L (unit, below) and U
  std::vector<int> perm_;     // row i of the factors is row perm_[i] of S
  std::vector<double> dinv_;  // 1 / U_ii
};

// True when every entry of v is finite: v * 0 sums to 0 then, and to NaN when an
// entry is infinite or NaN (a vectorised sum, where Eigen's allFinite() tests
// entry by entry).
inline bool AllFinite(const Eigen::VectorXd& v) { return (v.array() * 0.0).sum() == 0.0; }

// out -= A'y and out -= A x for the few dense equality rows (A column-major),
// in plain loops: a general matrix-vector kernel costs more in set-up than the
// arithmetic of a 6-row A. NP > 0: p as a compile-time constant (a full-rank
// grasp matrix has 6 rows), so that a column's sum stays in registers.
template <int NP>
void SubtractATransposeTimesP(const Eigen::MatrixXd& A, const Eigen::VectorXd& y,
                              Eigen::VectorXd* out) {
  const int p = NP > 0 ? NP : static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  const double* a = A.data();
  double* o = out->data();
  for (int j = 0; j < n; ++j) {
    // Two partial sums: half the chain of dependent additions per column.
    const double* aj = a + static_cast<size_t>(j) * p;
    double acc0 = 0, acc1 = 0;
    int e = 0;
    for (; e + 2 <= p; e += 2) {
      acc0 += aj[e] * y[e];
      acc1 += aj[e + 1] * y[e + 1];
    }
    if (e < p) acc0 += aj[e] * y[e];
    o[j] -= acc0 + acc1;
  }
}

template <int NP>
void SubtractATimesP(const Eigen::MatrixXd& A, const Eigen::VectorXd& x, Eigen::VectorXd* out) {
  const int p = NP > 0 ? NP : static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  const double* a = A.data();
  if (NP > 0) {
    // Column by column into p register accumulators.
    double acc[NP > 0 ? NP : 1] = {};
    for (int j = 0; j < n; ++j)
      for (int e = 0; e < NP; ++e) acc[e] += a[static_cast<size_t>(j) * NP + e] * x[j];
    for (int e = 0; e < NP; ++e) (*out)[e] -= acc[e];
    return;
  }
  // Row by row, each row's sum in a register: accumulating into out[e] column by
  // column would chain every update through memory.
  for (int e = 0; e < p; ++e) {
    double acc = 0;
    for (int j = 0; j < n; ++j) acc += a[static_cast<size_t>(j) * p + e] * x[j];
    (*out)[e] -= acc;
  }
}

void SubtractATransposeTimes(const Eigen::MatrixXd& A, const Eigen::VectorXd& y,
                             Eigen::VectorXd* out) {
  if (A.rows() == 6) return SubtractATransposeTimesP<6>(A, y, out);
  SubtractATransposeTimesP<0>(A, y, out);
}

void SubtractATimes(const Eigen::MatrixXd& A, const Eigen::VectorXd& x, Eigen::VectorXd* out) {
  if (A.rows() == 6) return SubtractATimesP<6>(A, x, out);
  SubtractATimesP<0>(A, x, out);
}

}  // namespace

const char* ToString(ConeStatus s) {
  switch (s) {
    case ConeStatus::kOptimal:
      return "optimal";
    case ConeStatus::kPrimalInfeasible:
      return "primal_infeasible";
    case ConeStatus::kDualInfeasible:
      return "dual_infeasible";
    case ConeStatus::kMaxIterations:
      return "max_iterations";
    case ConeStatus::kNumericalError:
      return "numerical_error";
  }
  return "unknown";
}

std::string ConeSolverSummary::BriefReport() const {
  std::ostringstream o;
  o << ToString(status) << ": iterations " << iterations << ", primal " << primal_objective
    << ", dual " << dual_objective << ", gap " << gap << ", pres " << primal_residual << ", dres "
    << dual_residual;
  if (status == ConeStatus::kPrimalInfeasible || status == ConeStatus::kDualInfeasible)
    o << ", certificate residual " << certificate_residual;
  if (!message.empty()) o << " (" << message << ")";
  return o.str();
}

int ConeProgram::num_block_vars() const {
  int n = 0;
  for (int s : block_sizes) n += s;
  return n;
}

int ConeProgram::block_offset(int k) const {
  int o = 0;
  for (int i = 0; i < k; ++i) o += block_sizes[i];
  return o;
}

Eigen::MatrixXd ConeProgram::DenseG() const {
  const int n = num_vars(), nbv = num_block_vars();
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(num_rows(), n);
  std::vector<int> off(num_blocks());
  for (int k = 0, o = 0; k < num_blocks(); ++k) {
    off[k] = o;
    o += block_sizes[k];
  }
  for (int r = 0; r < num_rows(); ++r) {
    const int k = row_block[r];
    if (k >= 0) G.row(r).segment(off[k], block_sizes[k]) = G_block.row(r).head(block_sizes[k]);
    if (num_globals > 0) G.row(r).tail(num_globals) = G_global.row(r);
  }
  (void)nbv;
  return G;
}

Eigen::MatrixXd ConeProgram::DenseP() const {
  const int n = num_vars();
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  int o = 0;
  for (int k = 0; k < num_blocks(); ++k) {
    if (!P_blocks.empty()) P.block(o, o, block_sizes[k], block_sizes[k]) = P_blocks[k];
    o += block_sizes[k];
  }
  if (P_globals.size() > 0) P.bottomRightCorner(num_globals, num_globals) = P_globals;
  return P;
}

bool ConeProgram::IsValid(std::string* why) const {
  for (int k = 0; k < num_blocks(); ++k)
    if (block_sizes[k] < 1 || block_sizes[k] > kMaxConeBlockSize)
      return Fail(why, "block_sizes[" + std::to_string(k) + "]: must be in [1, 6]");
  if (num_globals < 0 || num_globals > kMaxConeGlobals)
    return Fail(why, "num_globals: must be in [0, 4]");
  const int n = num_vars(), m = num_rows(), p = num_equalities();
  if (n == 0) return Fail(why, "no variables");
  if (num_rows() == 0) return Fail(why, "no inequality rows (K must not be empty)");
  if (c.size() != n) return Fail(why, "c: size must be num_vars");
  if (A.rows() != p || (p > 0 && A.cols() != n)) return Fail(why, "A: must be p x num_vars");
  if (!P_blocks.empty()) {
    if (static_cast<int>(P_blocks.size()) != num_blocks())
      return Fail(why, "P_blocks: one per block or none");
    for (int k = 0; k < num_blocks(); ++k) {
      const Eigen::MatrixXd& Pk = P_blocks[k];
      if (Pk.rows() != block_sizes[k] || Pk.cols() != block_sizes[k])
        return Fail(why, "P_blocks[" + std::to_string(k) + "]: wrong shape");
      if (!Pk.allFinite() ||
          (Pk - Pk.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + Pk.cwiseAbs().maxCoeff()))
        return Fail(why, "P_blocks[" + std::to_string(k) + "]: not finite and symmetric");
    }
  }
  if (P_globals.size() > 0 && (P_globals.rows() != num_globals || P_globals.cols() != num_globals))
    return Fail(why, "P_globals: must be num_globals square");
  if (num_linear < 0 || num_linear > m) return Fail(why, "num_linear: out of range");
  int rows = num_linear;
  for (int q : cone_sizes) {
    if (q < 2) return Fail(why, "cone_sizes: each cone needs >= 2 rows");
    rows += q;
  }
  if (rows != m) return Fail(why, "h: size must be num_linear + sum(cone_sizes)");
  if (static_cast<int>(row_block.size()) != m) return Fail(why, "row_block: one entry per row");
  if (G_block.rows() != m) return Fail(why, "G_block: one row per inequality row");
  if (G_global.rows() != m || G_global.cols() != num_globals)
    return Fail(why, "G_global: must be num_rows x num_globals");
  for (int r = 0; r < m; ++r) {
    const int k = row_block[r];
    if (k < -1 || k >= num_blocks()) return Fail(why, "row_block: index out of range");
    const int used = k >= 0 ? block_sizes[k] : 0;
    for (int j = used; j < kMaxConeBlockSize; ++j)
      if (G_block(r, j) != 0.0)
        return Fail(why, "G_block row " + std::to_string(r) + ": entries beyond its block");
  }
  for (int o = num_linear, j = 0; j < static_cast<int>(cone_sizes.size()); o += cone_sizes[j], ++j)
    for (int r = o + 1; r < o + cone_sizes[j]; ++r)
      if (row_block[r] != row_block[o])
        return Fail(why, "cone " + std::to_string(j) + ": its rows must share one block");
  if (!c.allFinite() || !b.allFinite() || !h.allFinite() || !A.allFinite() ||
      !G_block.allFinite() || !G_global.allFinite() || !P_globals.allFinite())
    return Fail(why, "data: not finite");
  return true;
}

bool ConeSolverOptions::IsValid(std::string* why) const {
  if (!(feasibility_tolerance > 0)) return Fail(why, "feasibility_tolerance: must be > 0");
  if (!(dual_feasibility_tolerance > 0))
    return Fail(why, "dual_feasibility_tolerance: must be > 0");
  if (!(absolute_gap_tolerance > 0)) return Fail(why, "absolute_gap_tolerance: must be > 0");
  if (!(relative_gap_tolerance > 0)) return Fail(why, "relative_gap_tolerance: must be > 0");
  if (max_iterations < 1) return Fail(why, "max_iterations: must be >= 1");
  if (!(step_fraction > 0 && step_fraction < 1)) return Fail(why, "step_fraction: in (0, 1)");
  if (!(static_regularization >= 0)) return Fail(why, "static_regularization: must be >= 0");
  if (!(fallback_regularization >= 0)) return Fail(why, "fallback_regularization: must be >= 0");
  if (max_refinement_steps < 0) return Fail(why, "max_refinement_steps: must be >= 0");
  if (!(min_step > 0)) return Fail(why, "min_step: must be > 0");
  return true;
}

double MaxStepInCone(const Eigen::VectorXd& u, const Eigen::VectorXd& d, int num_linear,
                     const std::vector<int>& cone_sizes) {
  return MaxStep(u, d, MakeLayout(num_linear, cone_sizes));
}

double ConeViolation(const Eigen::VectorXd& u, int num_linear, const std::vector<int>& cone_sizes) {
  return -MinEigen(u, MakeLayout(num_linear, cone_sizes));
}

// ---------------------------------------------------------------------------
// Workspace: everything the iteration needs, allocated once per problem shape.
struct ConeProgramSolver::Workspace {
  const ConeProgram* pr = nullptr;
  ConeSolverOptions opt;
  ConeLayout K;
  int n = 0, nbv = 0, ng = 0, p = 0, m = 0, nb = 0, ns = 0;
  int uniform_block_size = 0;  // the size of every block, or 0 when they differ
  bool h_is_zero = false;      // h = 0 (linf and capacity programs): W^-1 h = 0 needs no work
  std::vector<int> boff;       // block offsets
  std::vector<int> brow_ptr;   // CSR: rows of each block
  std::vector<int> brow;
  Eigen::MatrixXd P_dense;  // only for the dense path

  // NT scaling.
  Eigen::VectorXd lin_d;     // linear rows: W = diag(d)
  Eigen::VectorXd lin_dinv;  // 1 / d: W^-1 and the scaled rows by multiplication
  Eigen::VectorXd beta;      // per cone
  Eigen::VectorXd beta_inv;  // 1 / beta
  Eigen::VectorXd wbar;      // m (linear part unused)
  Eigen::VectorXd lambda;    // m

  // G and the scaled rows W^-1 G, stored block by block: the rows of block k (in
  // brow order) as a column-major cnt_k x (n_k + ng) matrix at gc_off[k] (its
  // block columns, then the globals; column stride gc_ld[k], a zero pad row when
  // cnt_k is odd); k = nb holds the rows without a block (globals only).
  // Column-major so that a block's columns are contiguous: the products run down
  // them two rows at a time, and the factorisation copies them whole.
  std::vector<double> Gc0, Gc;
  std::vector<size_t> gc_off;
  std::vector<int> gc_ld;     // column stride of block k: its row count rounded up to even
  std::vector<int> gc_lin;    // linear rows of block k (they precede its cone rows)
  std::vector<int> row_cone;  // cone of row r, or -1 for a linear row

  // Structured factorisation.
  std::vector<double> Rblk;     // per block: R of [W^-1 G_k; Pfactor 0; sqrt(delta) I 0]
  std::vector<double> Rdinv;    // per block: 1 / R_ii, i < block size (kB entries)
  std::vector<double> Pfac;     // per block: rows F' with P_k = F F' (kB x kB)
  size_t qr_stride = 0;         // qr_work per block of a FactorBlocks group
  std::vector<double> qr_work;  // kLockstep blocks' stacked rows (column-major)
  Eigen::MatrixXd X;            // nbv x p: C_k = R11^-T A_k'
  Eigen::MatrixXd Y;            // nbv x ng: R12 of every block, stacked
  Eigen::VectorXd r2, sol2;     // ns
  Eigen::MatrixXd S;            // ns x ns Schur complement on (globals, y)
  SmallLu lu;
  // Dense path.
  Eigen::MatrixXd Kd;
  Eigen::PartialPivLU<Eigen::MatrixXd> lud;

  // Vectors.
  Eigen::VectorXd x, y, s, z, dx, dy, ds, ds_u, dz, x1, y1, z1, x2, y2, z2;
  Eigen::VectorXd rx, ry, rz, bx, by, bz, hs, vm, vm2, ws_s, ws_z, dsa, dza, e_m;
  Eigen::VectorXd kr, ksol, ublk, re1, re2, re3, c1, c2, c3, tn, tx, ty, tz;
  Eigen::VectorXd lambda_sq;  // lambda o lambda
  double tau = 1, kappa = 1;
  // Regularisation level of the current factorisation: 0 uses
  // static_regularization; 1 adds a regularised Schur complement; 2 uses
  // fallback_regularization (and the Schur regularisation).
  int reg_level = 0;
  double last_refinement_error = 0.0;  // residual / (1 + |rhs|) of the last SolveKkt
  double direction_error = 0.0;        // max of it over the systems of one direction

  void Setup(const ConeProgram& program, const ConeSolverOptions& options);
  void IdentityScaling();
  bool ComputeScaling();
  void ApplyW(const Eigen::VectorXd& v, Eigen::VectorXd* out) const;     // out = W v
  void ApplyWinv(const Eigen::VectorXd& v, Eigen::VectorXd* out) const;  // out = W^-1 v
  void ScaleRows();
  bool Factor();
  bool FactorBlocks(int k, int count, double sqd);
  template <int NK, int NG>
  int StackBlockRows(int k, double sqd, double* M);
  template <int NK, int NG>
  bool FinishBlock(int k);
  // (sx, sy) = K_reg^-1 (rx, ry): rx has n entries, ry p.
  void SolveReg(const double* rx, const double* ry, double* sx, double* sy);
  template <int NK, int NG>
  void SolveRegBlocks(const double* rx, const double* ry, double* sx, double* sy);
  // (c1, c2, c3) = K_reg^-1 (e1, e2, e3); e3_is_zero: e3 = 0 (its products skipped).
  void InnerSolve(const Eigen::VectorXd& e1, const Eigen::VectorXd& e2, const Eigen::VectorXd& e3,
                  bool e3_is_zero);
  // out = M x and out += M' z for M = Gc0 (G) or Gc (W^-1 G), block by block
  // (loops of constant length for the GFO shapes).
  void RowsMul(const std::vector<double>& C, const Eigen::VectorXd& xv, Eigen::VectorXd* out) const;
  // kSubtract: out -= M' z instead.
  template <bool kSubtract>
  void RowsTAdd(const std::vector<double>& C, const Eigen::VectorXd& zv,
                Eigen::VectorXd* out) const;
  void GtMul(const Eigen::VectorXd& xv, Eigen::VectorXd* out) const;   // out = Gt x
  void GtTAdd(const Eigen::VectorXd& zv, Eigen::VectorXd* out) const;  // out += Gt' z
  void GtTSub(const Eigen::VectorXd& zv, Eigen::VectorXd* out) const;  // out -= Gt' z
  bool SolveKkt(const Eigen::VectorXd& bxv, const Eigen::VectorXd& byv, const Eigen::VectorXd& bzt,
                Eigen::VectorXd* dxo, Eigen::VectorXd* dyo, Eigen::VectorXd* dzt);
  void Gmul(const Eigen::VectorXd& xv, Eigen::VectorXd* out) const;   // out = G x
  void GTmul(const Eigen::VectorXd& zv, Eigen::VectorXd* out) const;  // out = G' z
  void Pmul(const Eigen::VectorXd& xv, Eigen::VectorXd* out) const;   // out = P x
};

void ConeProgramSolver::Workspace::Setup(const ConeProgram& program,
                                         const ConeSolverOptions& options) {
  pr = &program;
  opt = options;
  K = MakeLayout(program.num_linear, program.cone_sizes);
  n = program.num_vars();
  nbv = program.num_block_vars();
  ng = program.num_globals;
  p = program.num_equalities();
  m = program.num_rows();
  nb = program.num_blocks();
  ns = ng + p;
  h_is_zero = program.h.isZero(0.0);
  boff.assign(nb + 1, 0);
  uniform_block_size = nb > 0 ? program.block_sizes[0] : 0;
  for (int bs : program.block_sizes)
    if (bs != uniform_block_size) uniform_block_size = 0;
  for (int k = 0; k < nb; ++k) boff[k + 1] = boff[k] + program.block_sizes[k];
  brow_ptr.assign(nb + 2, 0);  // last bucket: rows without a block
  for (int r = 0; r < m; ++r) {
    const int k = program.row_block[r] >= 0 ? program.row_block[r] : nb;
    ++brow_ptr[k + 1];
  }
  for (int k = 0; k <= nb; ++k) brow_ptr[k + 1] += brow_ptr[k];
  brow.assign(m, 0);
  std::vector<int> fill(brow_ptr.begin(), brow_ptr.end() - 1);
  for (int r = 0; r < m; ++r) {
    const int k = program.row_block[r] >= 0 ? program.row_block[r] : nb;
    brow[fill[k]++] = r;
  }
  lin_d.resize(K.l);
  lin_dinv.resize(K.l);
  beta.resize(K.size.size());
  beta_inv.resize(K.size.size());
  wbar.resize(m);
  lambda.resize(m);
  // Columns of even length (a zero row pads an odd count) so that the row
  // products can take the rows two at a time.
  gc_off.assign(nb + 2, 0);
  gc_ld.assign(nb + 1, 0);
  gc_lin.assign(nb + 1, 0);
  for (int k = 0; k <= nb; ++k) {
    const int cnt = brow_ptr[k + 1] - brow_ptr[k], nk = k < nb ? program.block_sizes[k] : 0;
    gc_ld[k] = cnt + (cnt & 1);
    gc_off[k + 1] = gc_off[k] + static_cast<size_t>(gc_ld[k]) * (nk + ng);
    for (int t = brow_ptr[k]; t < brow_ptr[k + 1]; ++t)
      if (brow[t] < K.l) ++gc_lin[k];
  }
  Gc0.assign(gc_off[nb + 1], 0.0);
  for (int k = 0; k <= nb; ++k) {
    const int t0 = brow_ptr[k], cnt = brow_ptr[k + 1] - t0, ld = gc_ld[k];
    const int nk = k < nb ? program.block_sizes[k] : 0;
    double* C = Gc0.data() + gc_off[k];
    for (int t = 0; t < cnt; ++t) {
      const int r = brow[t0 + t];
      for (int i = 0; i < nk; ++i) C[static_cast<size_t>(i) * ld + t] = program.G_block(r, i);
      for (int g = 0; g < ng; ++g) C[static_cast<size_t>(nk + g) * ld + t] = program.G_global(r, g);
    }
  }
  Gc = Gc0;
  row_cone.assign(m, -1);
  for (size_t j = 0; j < K.size.size(); ++j)
    for (int i = 0; i < K.size[j]; ++i) row_cone[K.offset[j] + i] = static_cast<int>(j);
  Rblk.assign(static_cast<size_t>(nb) * kRc * kRc, 0.0);
  Rdinv.assign(static_cast<size_t>(nb) * kB, 0.0);
  size_t qr_size = 0;
  for (int k = 0; k < nb; ++k)
    qr_size = std::max(
        qr_size,
        static_cast<size_t>(brow_ptr[k + 1] - brow_ptr[k] + 2 * program.block_sizes[k] + 1) *
            (program.block_sizes[k] + ng));  // + 1: HouseholderFixed's pad row
  qr_work.assign(kLockstep * qr_size, 0.0);  // kLockstep blocks at once (FactorBlocks)
  qr_stride = qr_size;
  X.resize(nbv, p);
  Y.resize(nbv, ng);
  Pfac.assign(static_cast<size_t>(nb) * kB * kB, 0.0);
  if (!program.P_blocks.empty()) {
    for (int k = 0; k < nb; ++k) {
      const int nk = program.block_sizes[k];
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(program.P_blocks[k]);
      for (int i = 0; i < nk; ++i) {
        const double sq = std::sqrt(std::max(eig.eigenvalues()[i], 0.0));
        for (int j = 0; j < nk; ++j)
          Pfac[static_cast<size_t>(k) * kB * kB + i * kB + j] = sq * eig.eigenvectors()(j, i);
      }
    }
  }
  r2.resize(ns);
  sol2.resize(ns);
  S.resize(ns, ns);
  if (options.use_dense_kkt) {
    P_dense = program.DenseP();
    Kd.resize(n + p + m, n + p + m);
    lud = Eigen::PartialPivLU<Eigen::MatrixXd>(n + p + m);
  }
  for (Eigen::VectorXd* v : {&x, &dx, &x1, &x2, &rx, &bx, &ublk}) v->resize(n);
  for (Eigen::VectorXd* v : {&y, &dy, &y1, &y2, &ry, &by}) v->resize(p);
  for (Eigen::VectorXd* v : {&s, &z, &ds, &ds_u, &dz, &z1, &z2, &rz, &bz, &hs, &vm, &vm2, &ws_s,
                             &ws_z, &dsa, &dza, &e_m, &lambda_sq})
    v->resize(m);
  for (Eigen::VectorXd* v : {&kr, &ksol}) v->resize(n + p + (options.use_dense_kkt ? m : 0));
  for (Eigen::VectorXd* v : {&re1, &c1, &tn, &tx}) v->resize(n);
  for (Eigen::VectorXd* v : {&re2, &c2, &ty}) v->resize(p);
  for (Eigen::VectorXd* v : {&re3, &c3, &tz}) v->resize(m);
  e_m.setZero();
  AddIdentity(1.0, &e_m, K);
}

void ConeProgramSolver::Workspace::IdentityScaling() {
  lin_d.setOnes();
  lin_dinv.setOnes();
  beta.setOnes();
  beta_inv.setOnes();
  wbar.setZero();
  for (int o : K.offset) wbar[o] = 1.0;
}

// Nesterov-Todd scaling point of (s, z), Vandenberghe (2010) sec. 4, and
// lambda = W z (= W^-1 s).
bool ConeProgramSolver::Workspace::ComputeScaling() {
  for (int i = 0; i < K.l; ++i)
    if (!(s[i] > 0 && z[i] > 0)) return false;
  for (int i = 0; i < K.l; ++i) {
    lin_d[i] = std::sqrt(s[i] / z[i]);
    lin_dinv[i] = 1.0 / lin_d[i];
    lambda[i] = std::sqrt(s[i] * z[i]);
  }
  for (size_t j = 0; j < K.size.size(); ++j) {
    const int o = K.offset[j], q = K.size[j];
    const double sd = SocDet(&s[o], q), zd = SocDet(&z[o], q);
    if (!(sd > 0 && zd > 0)) return false;
    const double sn = std::sqrt(sd), zn = std::sqrt(zd);
    double dot = 0;
    for (int i = 0; i < q; ++i) dot += s[o + i] * z[o + i];
    dot /= sn * zn;
    const double gamma = std::sqrt(std::max((1.0 + dot) / 2.0, 0.0));
    if (!(gamma > 0)) return false;
    wbar[o] = (s[o] / sn + z[o] / zn) / (2 * gamma);
    for (int i = 1; i < q; ++i) wbar[o + i] = (s[o + i] / sn - z[o + i] / zn) / (2 * gamma);
    beta[j] = std::sqrt(sn / zn);
    beta_inv[j] = 1.0 / beta[j];
    // lambda = W z on this cone (ApplyW's formula).
    double w1z1 = 0;
    for (int i = 1; i < q; ++i) w1z1 += wbar[o + i] * z[o + i];
    const double z0 = z[o], c = z0 + w1z1 / (1.0 + wbar[o]);
    lambda[o] = beta[j] * (wbar[o] * z0 + w1z1);
    for (int i = 1; i < q; ++i) lambda[o + i] = beta[j] * (z[o + i] + c * wbar[o + i]);
  }
  return true;
}

// W = beta [w0, w1'; w1, I + w1 w1'/(1 + w0)] for a cone (Vandenberghe 2010,
// the hyperbolic Householder form), W^-1 = (1/beta) [w0, -w1'; -w1, I + w1 w1'/(1 + w0)].
void ConeProgramSolver::Workspace::ApplyW(const Eigen::VectorXd& v, Eigen::VectorXd* out) const {
  for (int i = 0; i < K.l; ++i) (*out)[i] = lin_d[i] * v[i];
  for (size_t j = 0; j < K.size.size(); ++j) {
    const int o = K.offset[j], q = K.size[j];
    double w1v1 = 0;
    for (int i = 1; i < q; ++i) w1v1 += wbar[o + i] * v[o + i];
    const double v0 = v[o], c = v0 + w1v1 / (1.0 + wbar[o]);
    (*out)[o] = beta[j] * (wbar[o] * v0 + w1v1);
    for (int i = 1; i < q; ++i) (*out)[o + i] = beta[j] * (v[o + i] + c * wbar[o + i]);
  }
}

void ConeProgramSolver::Workspace::ApplyWinv(const Eigen::VectorXd& v, Eigen::VectorXd* out) const {
  for (int i = 0; i < K.l; ++i) (*out)[i] = v[i] * lin_dinv[i];
  for (size_t j = 0; j < K.size.size(); ++j) {
    const int o = K.offset[j], q = K.size[j];
    double w1v1 = 0;
    for (int i = 1; i < q; ++i) w1v1 += wbar[o + i] * v[o + i];
    const double v0 = v[o], c = -v0 + w1v1 / (1.0 + wbar[o]);
    const double ib = beta_inv[j];
    (*out)[o] = (wbar[o] * v0 - w1v1) * ib;
    for (int i = 1; i < q; ++i) (*out)[o + i] = (v[o + i] + c * wbar[o + i]) * ib;
  }
}

// Gc = W^-1 G, block by block: a block's linear rows (they come first, brow
// being ascending) scaled by 1/d; each cone's rows, consecutive in the block,
// transformed as one piece of every column (ApplyWinv's formula).
void ConeProgramSolver::Workspace::ScaleRows() {
  const ConeProgram& P = *pr;
  for (int k = 0; k <= nb; ++k) {
    const int t0 = brow_ptr[k], cnt = brow_ptr[k + 1] - t0, ld = gc_ld[k], nl = gc_lin[k];
    const int nc = (k < nb ? P.block_sizes[k] : 0) + ng;
    const double* C0 = Gc0.data() + gc_off[k];
    double* C = Gc.data() + gc_off[k];
    for (int t = 0; t < nl; ++t) {
      const double inv = lin_dinv[brow[t0 + t]];
      for (int c = 0; c < nc; ++c)
        C[static_cast<size_t>(c) * ld + t] = C0[static_cast<size_t>(c) * ld + t] * inv;
    }
    for (int t = nl; t < cnt;) {
      const int j = row_cone[brow[t0 + t]];
      const int o = K.offset[j], q = K.size[j];
      const double ib = beta_inv[j], w0 = wbar[o], w1 = 1.0 / (1.0 + w0);
      for (int c = 0; c < nc; ++c) {
        const double* g0 = C0 + static_cast<size_t>(c) * ld + t;
        double* gt = C + static_cast<size_t>(c) * ld + t;
        double w1g = 0;
        for (int i = 1; i < q; ++i) w1g += wbar[o + i] * g0[i];
        const double cg = -g0[0] + w1g * w1;
        gt[0] = ib * (w0 * g0[0] - w1g);
        for (int i = 1; i < q; ++i) gt[i] = ib * (g0[i] + wbar[o + i] * cg);
      }
      t += q;
    }
  }
}

// Row count at which HouseholderFixed takes a block's stacked rows (rows_used
// rounded up to even), or 0 when the generic HouseholderR does.
inline int FixedRows(int nc, int rows_used) {
  const int rows = rows_used + (rows_used & 1);
  return (nc == 3 || nc == 4) && rows >= 8 && rows <= 24 ? rows : 0;
}

// The stacked rows [W^-1 G_k; F' 0; sqrt(delta) I 0] of block k into M,
// column-major, padded with a zero row for HouseholderFixed; returns the row
// count. Setup sized qr_work for kLockstep of them (each nrows_g + 2 nk + 1 rows).
template <int NK, int NG>
int ConeProgramSolver::Workspace::StackBlockRows(int k, double sqd, double* M) {
  const ConeProgram& P = *pr;
  const int nk = NK > 0 ? NK : P.block_sizes[k], ng = NK > 0 ? NG : this->ng;
  const int nc = nk + ng;
  const int nrows_g = brow_ptr[k + 1] - brow_ptr[k];
  const bool has_p = !P.P_blocks.empty();
  const int rows_used = nrows_g + nk + (has_p ? nk : 0);
  const int fixed = FixedRows(nc, rows_used);
  const int rows = fixed > 0 ? fixed : rows_used;
  const double* C = Gc.data() + gc_off[k];
  for (int j = 0; j < nc; ++j) {
    double* col = M + static_cast<size_t>(j) * rows;
    const double* src = C + static_cast<size_t>(j) * gc_ld[k];
    for (int t = 0; t < nrows_g; ++t) col[t] = src[t];
    for (int i = 0; i < nk; ++i) col[nrows_g + i] = i == j ? sqd : 0.0;
    if (has_p) {
      const double* F = &Pfac[static_cast<size_t>(k) * kB * kB];
      for (int i = 0; i < nk; ++i) col[nrows_g + nk + i] = j < nk ? F[i * kB + j] : 0.0;
    }
    for (int i = rows_used; i < rows; ++i) col[i] = 0.0;
  }
  return rows;
}

// Blocks k .. k + count - 1 (count 1, 2 or kLockstep blocks of one shape) of
// Factor(): R of each block's stacked rows, then each block's part of the
// Schur complement S (FinishBlock).
bool ConeProgramSolver::Workspace::FactorBlocks(int k, int count, double sqd) {
  const ConeProgram& P = *pr;
  const int nk = P.block_sizes[k], nc = nk + ng;
  double* Ms[kLockstep];
  double* Rs[kLockstep];
  int rows[kLockstep] = {};
  for (int q = 0; q < count; ++q) {
    Ms[q] = qr_work.data() + q * qr_stride;
    Rs[q] = &Rblk[static_cast<size_t>(k + q) * kRc * kRc];
  }
  for (int q = 0; q < count; ++q) {
    if (nk == 3 && ng == 1)
      rows[q] = StackBlockRows<3, 1>(k + q, sqd, Ms[q]);
    else if (nk == 3 && ng == 0)
      rows[q] = StackBlockRows<3, 0>(k + q, sqd, Ms[q]);
    else
      rows[q] = StackBlockRows<0, 0>(k + q, sqd, Ms[q]);
  }
  bool fixed = FixedRows(nc, rows[0]) == rows[0];
  for (int q = 1; q < count; ++q) fixed = fixed && rows[q] == rows[0];
  bool done = false;
  auto run = [&](auto nc_c) {
    constexpr int NC = decltype(nc_c)::value;
    if (count == kLockstep) return HouseholderFixedRows<NC, kLockstep>(Ms, rows[0], Rs);
    if (count == 2) return HouseholderFixedRows<NC, 2>(Ms, rows[0], Rs);
    return HouseholderFixedRows<NC, 1>(Ms, rows[0], Rs);
  };
  if (fixed && nc == 4)
    done = run(std::integral_constant<int, 4>());
  else if (fixed && nc == 3)
    done = run(std::integral_constant<int, 3>());
  if (!done)
    for (int q = 0; q < count; ++q) HouseholderR(Ms[q], rows[q], nc, Rs[q]);
  for (int q = 0; q < count; ++q) {
    bool ok;
    if (nk == 3 && ng == 1)
      ok = FinishBlock<3, 1>(k + q);
    else if (nk == 3 && ng == 0)
      ok = FinishBlock<3, 0>(k + q);
    else if (nk == 4 && ng == 1)
      ok = FinishBlock<4, 1>(k + q);
    else
      ok = FinishBlock<0, 0>(k + q);
    if (!ok) return false;
  }
  return true;
}

// The rest of block k's part of Factor() once its R is complete: the
// reciprocal diagonal, the checks, and the block's part of the Schur
// complement. NK, NG > 0: the block and global sizes as compile-time constants
// (the common shapes); 0: read at run time.
template <int NK, int NG>
bool ConeProgramSolver::Workspace::FinishBlock(int k) {
  const ConeProgram& P = *pr;
  const int nk = NK > 0 ? NK : P.block_sizes[k], ng = NK > 0 ? NG : this->ng;
  const int o = boff[k];
  const double* R = &Rblk[static_cast<size_t>(k) * kRc * kRc];
  double* dinv = &Rdinv[static_cast<size_t>(k) * kB];
  for (int i = 0; i < nk; ++i) {
    if (!(std::abs(R[i * kRc + i]) > 0)) return false;
    dinv[i] = 1.0 / R[i * kRc + i];
  }
  // S_gg += R22'R22 (R22 upper triangular, ng x ng).
  for (int a = 0; a < ng; ++a)
    for (int c = 0; c < ng; ++c) {
      double acc = 0;
      for (int t = 0; t <= std::min(a, c); ++t)
        acc += R[(nk + t) * kRc + nk + a] * R[(nk + t) * kRc + nk + c];
      S(a, c) += acc;
    }
  // C_k = R11^-T A_k' (nk x p) into the stacked X, R12 into the stacked Y;
  // Factor() forms S_gy -= Y'X and S_yy -= X'X once for all blocks (long
  // contiguous columns instead of 3-element pieces).
  for (int e = 0; e < p; ++e) {
    for (int i = 0; i < nk; ++i) X(o + i, e) = P.A(e, o + i);
    SolveR11T(R, dinv, nk, &X(o, e), 1);
  }
  for (int g = 0; g < ng; ++g)
    for (int i = 0; i < nk; ++i) Y(o + i, g) = R[i * kRc + nk + g];
  return true;
}

// Factors the regularised reduced KKT matrix [H + dI, A'; A, -dI], H = P + Gt'Gt.
bool ConeProgramSolver::Workspace::Factor() {
  const ConeProgram& P = *pr;
  const double delta = reg_level < 2 ? opt.static_regularization : opt.fallback_regularization;
  ScaleRows();
  if (opt.use_dense_kkt) {
    // Reference path: assemble the whole reduced matrix densely.
    Eigen::MatrixXd Gt = Eigen::MatrixXd::Zero(m, n);
    for (int k = 0; k <= nb; ++k) {
      const int t0 = brow_ptr[k], cnt = brow_ptr[k + 1] - t0, ld = gc_ld[k];
      const int nk = k < nb ? P.block_sizes[k] : 0;
      const double* C = Gc.data() + gc_off[k];
      for (int t = 0; t < cnt; ++t) {
        const int r = brow[t0 + t];
        for (int i = 0; i < nk; ++i) Gt(r, boff[k] + i) = C[static_cast<size_t>(i) * ld + t];
        for (int g = 0; g < ng; ++g) Gt(r, nbv + g) = C[static_cast<size_t>(nk + g) * ld + t];
      }
    }
    // [P + dI, A', Gt'; A, -dI, 0; Gt, 0, -I]
    Kd.setZero();
    Kd.topLeftCorner(n, n) = P_dense;
    Kd.topLeftCorner(n, n).diagonal().array() += delta;
    if (p > 0) {
      Kd.block(0, n, n, p) = P.A.transpose();
      Kd.block(n, 0, p, n) = P.A;
      Kd.block(n, n, p, p).diagonal().array() -= delta;
    }
    Kd.block(0, n + p, n, m) = Gt.transpose();
    Kd.block(n + p, 0, m, n) = Gt;
    Kd.bottomRightCorner(m, m).diagonal().array() -= 1.0;
    lud.compute(Kd);
    return true;
  }
  S.setZero();
  for (int g = 0; g < ng; ++g) S(g, g) += delta;
  for (int i = 0; i < p; ++i) S(ng + i, ng + i) -= delta;
  if (P.P_globals.size() > 0) S.topLeftCorner(ng, ng) += P.P_globals;
  if (p > 0 && ng > 0) {
    S.block(ng, 0, p, ng) = P.A.rightCols(ng);
    S.block(0, ng, ng, p) = P.A.rightCols(ng).transpose();
  }
  // Rows without a block add their (W^-1 G_g)'(W^-1 G_g); block rows enter through R22 below.
  {
    const int cnt = brow_ptr[nb + 1] - brow_ptr[nb], ld = gc_ld[nb];
    const double* C = Gc.data() + gc_off[nb];
    for (int a = 0; a < ng; ++a)
      for (int c = 0; c < ng; ++c)
        S(a, c) += Dot(C + static_cast<size_t>(a) * ld, C + static_cast<size_t>(c) * ld, cnt);
  }
  const double sqd = std::sqrt(delta);
  for (int k = 0; k < nb;) {
    // Blocks of one shape together (HouseholderFixed's lockstep): kLockstep, 2 or 1.
    const auto same = [&](int a) {
      return P.block_sizes[a] == P.block_sizes[k] &&
             brow_ptr[a + 1] - brow_ptr[a] == brow_ptr[k + 1] - brow_ptr[k];
    };
    int run = 1;
    while (run < kLockstep && k + run < nb && same(k + run)) ++run;
    const int count = run == kLockstep ? kLockstep : (run >= 2 ? 2 : 1);
    if (!FactorBlocks(k, count, sqd)) return false;
    k += count;
  }
  for (int g = 0; g < ng; ++g)
    for (int e = 0; e < p; ++e) {
      const double yx = Dot(&Y(0, g), &X(0, e), nbv);
      S(g, ng + e) -= yx;
      S(ng + e, g) -= yx;
    }
  for (int e = 0; e < p; ++e)
    for (int f = e; f < p; ++f) {
      S(ng + e, ng + f) -= Dot(&X(0, e), &X(0, f), nbv);
      S(ng + f, ng + e) = S(ng + e, ng + f);
    }
  if (!S.allFinite()) return false;
  if (ns > 0) {
    lu.Compute(S);
    // A (numerically) singular Schur complement, e.g. identical contacts: regularise
    // it more (quasi-definite signs) and let the refinement remove the perturbation.
    if (reg_level > 0) {
      const double d2 = 1e-10 * std::max(1.0, S.cwiseAbs().maxCoeff());
      for (int g = 0; g < ng; ++g) S(g, g) += d2;
      for (int e = 0; e < p; ++e) S(ng + e, ng + e) -= d2;
      lu.Compute(S);
    }
  }
  return true;
}

// (sx, sy) = K_reg^-1 (rx, ry) for the reduced system.
void ConeProgramSolver::Workspace::SolveReg(const double* rx, const double* ry, double* sx,
                                            double* sy) {
  if (opt.use_dense_kkt) {
    for (int i = 0; i < n; ++i) kr[i] = rx[i];
    for (int e = 0; e < p; ++e) kr[n + e] = ry[e];
    ksol = lud.solve(kr);
    for (int i = 0; i < n; ++i) sx[i] = ksol[i];
    for (int e = 0; e < p; ++e) sy[e] = ksol[n + e];
    return;
  }
  if (uniform_block_size == 3 && ng == 1) return SolveRegBlocks<3, 1>(rx, ry, sx, sy);
  if (uniform_block_size == 3 && ng == 0) return SolveRegBlocks<3, 0>(rx, ry, sx, sy);
  SolveRegBlocks<0, 0>(rx, ry, sx, sy);
}

// SolveReg with compile-time block and global sizes (NK > 0: every block has NK variables).
template <int NK, int NG>
void ConeProgramSolver::Workspace::SolveRegBlocks(const double* rx, const double* ry, double* sx,
                                                  double* sy) {
  const ConeProgram& P = *pr;
  const int ng = NK > 0 ? NG : this->ng;
  // u_k = R11^-T r_k; rhs2 = [r_g - Y'u; r_y - X'u] (Y, X: R12 and C_k of every block, stacked).
  for (int k = 0; k < nb; ++k) {
    const int nk = NK > 0 ? NK : P.block_sizes[k], o = boff[k];
    const double* R = &Rblk[static_cast<size_t>(k) * kRc * kRc];
    double* u = &ublk[o];
    for (int i = 0; i < nk; ++i) u[i] = rx[o + i];
    SolveR11T(R, &Rdinv[static_cast<size_t>(k) * kB], nk, u, 1);
  }
  for (int g = 0; g < ng; ++g) r2[g] = rx[nbv + g] - Dot(&Y(0, g), ublk.data(), nbv);
  for (int e = 0; e < p; ++e) r2[ng + e] = ry[e] - Dot(&X(0, e), ublk.data(), nbv);
  if (ns > 0) lu.Solve(r2.data(), sol2.data());
  for (int i = 0; i < ng; ++i) sx[nbv + i] = sol2[i];
  for (int e = 0; e < p; ++e) sy[e] = sol2[ng + e];
  // x_k = R11^-1 (u_k - R12 x_g - C_k y)
  double* u = ublk.data();
  for (int g = 0; g < ng; ++g) {
    const double* Yg = &Y(0, g);
    const double v = sol2[g];
    for (int i = 0; i < nbv; ++i) u[i] -= Yg[i] * v;
  }
  for (int e = 0; e < p; ++e) {
    const double* Xe = &X(0, e);
    const double v = sol2[ng + e];
    for (int i = 0; i < nbv; ++i) u[i] -= Xe[i] * v;
  }
  for (int k = 0; k < nb; ++k) {
    const int nk = NK > 0 ? NK : P.block_sizes[k], o = boff[k];
    double* xk = sx + o;
    for (int i = 0; i < nk; ++i) xk[i] = u[o + i];
    SolveR11(&Rblk[static_cast<size_t>(k) * kRc * kRc], &Rdinv[static_cast<size_t>(k) * kB], nk,
             xk);
  }
}

void ConeProgramSolver::Workspace::Pmul(const Eigen::VectorXd& xv, Eigen::VectorXd* out) const {
  const ConeProgram& P = *pr;
  out->setZero();
  if (!P.P_blocks.empty())
    for (int k = 0; k < nb; ++k)
      out->segment(boff[k], P.block_sizes[k]).noalias() =
          P.P_blocks[k] * xv.segment(boff[k], P.block_sizes[k]);
  if (P.P_globals.size() > 0) out->tail(ng).noalias() = P.P_globals * xv.tail(ng);
}

// The rows of one block (or the rows without a block: nk = 0), stored as the
// column-major matrix C (cnt rows, column stride ld even, zero pad row):
// out[rows[t]] = C(t, :) [xb; xg]. Two rows at a time, as one vector of two;
// an odd last row on its own. NB, NG: nk and ng as compile-time constants when
// NB > 0 and NG >= 0, read at run time otherwise.
template <int NB, int NG>
inline void ColumnsMulBlock(const double* C, int cnt, int ld, const int* rows, const double* xb,
                            const double* xg, int nk_dynamic, int ng_dynamic, double* out) {
  using Pair = Eigen::Vector2d;
  using PairMap = Eigen::Map<const Pair>;
  const int nk = NB > 0 ? NB : nk_dynamic, ng = NG >= 0 ? NG : ng_dynamic;
  Pair xbp[NB > 0 ? NB : kB], xgp[NG > 0 ? NG : kMaxConeGlobals];
  for (int i = 0; i < nk; ++i) xbp[i].setConstant(xb[i]);
  for (int g = 0; g < ng; ++g) xgp[g].setConstant(xg[g]);
  const int pairs = cnt / 2;
  for (int t = 0; t < 2 * pairs; t += 2) {
    // (The first product starts the sum: no addition to zero.)
    Pair a = nk > 0 ? Pair(PairMap(C + t).cwiseProduct(xbp[0])) : Pair::Zero();
    for (int i = 1; i < nk; ++i)
      a += PairMap(C + static_cast<size_t>(i) * ld + t).cwiseProduct(xbp[i]);
    for (int g = 0; g < ng; ++g)
      a += PairMap(C + static_cast<size_t>(nk + g) * ld + t).cwiseProduct(xgp[g]);
    out[rows[t]] = a[0];
    out[rows[t + 1]] = a[1];
  }
  if (cnt & 1) {  // the last row (its pair is the pad row)
    const int t = cnt - 1;
    double a = 0;
    for (int i = 0; i < nk; ++i) a += C[static_cast<size_t>(i) * ld + t] * xb[i];
    for (int g = 0; g < ng; ++g) a += C[static_cast<size_t>(nk + g) * ld + t] * xg[g];
    out[rows[t]] = a;
  }
}

// The same rows, transposed: ob[0..nk) += C(:, :nk)' z[rows] (-= for kSubtract)
// and og[0..ng) += C(:, nk:)' z[rows] (the block's part of the global sums).
template <int NB, int NG, bool kSubtract>
inline void ColumnsTAddBlock(const double* C, int cnt, int ld, const int* rows, const double* z,
                             int nk_dynamic, int ng_dynamic, double* ob, double* og) {
  using Pair = Eigen::Vector2d;
  using PairMap = Eigen::Map<const Pair>;
  const int nk = NB > 0 ? NB : nk_dynamic, ng = NG >= 0 ? NG : ng_dynamic;
  Pair acc[NB > 0 ? NB : kB], accg[NG > 0 ? NG : kMaxConeGlobals];
  for (int i = 0; i < nk; ++i) acc[i].setZero();
  for (int g = 0; g < ng; ++g) accg[g].setZero();
  for (int t = 0; t < cnt; t += 2) {
    // The pad row's C entries are zero; its z must be finite, so 0.
    const Pair zt(z[rows[t]], t + 1 < cnt ? z[rows[t + 1]] : 0.0);
    for (int i = 0; i < nk; ++i)
      acc[i] += PairMap(C + static_cast<size_t>(i) * ld + t).cwiseProduct(zt);
    for (int g = 0; g < ng; ++g)
      accg[g] += PairMap(C + static_cast<size_t>(nk + g) * ld + t).cwiseProduct(zt);
  }
  for (int i = 0; i < nk; ++i) ob[i] += kSubtract ? -acc[i].sum() : acc[i].sum();
  for (int g = 0; g < ng; ++g) og[g] += accg[g].sum();
}

// Dispatches f<NB, NG>() on the block size nk (3, 4, or run time) and the
// number of globals ng (0, 1, or run time): the shapes of the GFO programs get
// loops of constant length.
template <typename F>
inline void DispatchShape(int nk, int ng, F&& f) {
  auto with_nb = [&](auto nb_tag) {
    constexpr int NB = decltype(nb_tag)::value;
    if (ng == 1)
      f(std::integral_constant<int, NB>(), std::integral_constant<int, 1>());
    else if (ng == 0)
      f(std::integral_constant<int, NB>(), std::integral_constant<int, 0>());
    else
      f(std::integral_constant<int, NB>(), std::integral_constant<int, -1>());
  };
  if (nk == 3)
    with_nb(std::integral_constant<int, 3>());
  else if (nk == 4)
    with_nb(std::integral_constant<int, 4>());
  else
    with_nb(std::integral_constant<int, 0>());
}

void ConeProgramSolver::Workspace::RowsMul(const std::vector<double>& C, const Eigen::VectorXd& xv,
                                           Eigen::VectorXd* out) const {
  const ConeProgram& P = *pr;
  double* o = out->data();
  const double* xg = xv.data() + nbv;
  for (int k = 0; k <= nb; ++k) {  // k = nb: the rows without a block
    const int nk = k < nb ? P.block_sizes[k] : 0;
    const double* xb = xv.data() + (k < nb ? boff[k] : 0);
    const int* rows = brow.data() + brow_ptr[k];
    const int cnt = brow_ptr[k + 1] - brow_ptr[k];
    if (cnt == 0) continue;
    const double* Ck = C.data() + gc_off[k];
    DispatchShape(nk, ng, [&](auto nb_c, auto ng_c) {
      ColumnsMulBlock<decltype(nb_c)::value, decltype(ng_c)::value>(Ck, cnt, gc_ld[k], rows, xb, xg,
                                                                    nk, ng, o);
    });
  }
}

template <bool kSubtract>
void ConeProgramSolver::Workspace::RowsTAdd(const std::vector<double>& C, const Eigen::VectorXd& zv,
                                            Eigen::VectorXd* out) const {
  const ConeProgram& P = *pr;
  double* o = out->data();
  const double* z = zv.data();
  double og[kMaxConeGlobals] = {};
  double unused[kB];
  for (int k = 0; k <= nb; ++k) {  // k = nb: the rows without a block
    const int nk = k < nb ? P.block_sizes[k] : 0;
    double* ob = k < nb ? o + boff[k] : unused;
    const int* rows = brow.data() + brow_ptr[k];
    const int cnt = brow_ptr[k + 1] - brow_ptr[k];
    if (cnt == 0) continue;
    const double* Ck = C.data() + gc_off[k];
    DispatchShape(nk, ng, [&](auto nb_c, auto ng_c) {
      ColumnsTAddBlock<decltype(nb_c)::value, decltype(ng_c)::value, kSubtract>(
          Ck, cnt, gc_ld[k], rows, z, nk, ng, ob, og);
    });
  }
  for (int g = 0; g < ng; ++g) o[nbv + g] += kSubtract ? -og[g] : og[g];
}

void ConeProgramSolver::Workspace::GtMul(const Eigen::VectorXd& xv, Eigen::VectorXd* out) const {
  RowsMul(Gc, xv, out);
}

void ConeProgramSolver::Workspace::GtTAdd(const Eigen::VectorXd& zv, Eigen::VectorXd* out) const {
  RowsTAdd<false>(Gc, zv, out);
}

void ConeProgramSolver::Workspace::GtTSub(const Eigen::VectorXd& zv, Eigen::VectorXd* out) const {
  RowsTAdd<true>(Gc, zv, out);
}

void ConeProgramSolver::Workspace::Gmul(const Eigen::VectorXd& xv, Eigen::VectorXd* out) const {
  RowsMul(Gc0, xv, out);
}

void ConeProgramSolver::Workspace::GTmul(const Eigen::VectorXd& zv, Eigen::VectorXd* out) const {
  out->setZero();
  RowsTAdd<false>(Gc0, zv, out);
}

// One solve with the regularised factorisation: (e1, e2, e3) -> (c1, c2, c3).
void ConeProgramSolver::Workspace::InnerSolve(const Eigen::VectorXd& e1, const Eigen::VectorXd& e2,
                                              const Eigen::VectorXd& e3, bool e3_is_zero) {
  if (opt.use_dense_kkt) {
    kr.head(n) = e1;
    kr.segment(n, p) = e2;
    kr.tail(m) = e3;
    ksol = lud.solve(kr);
    c1 = ksol.head(n);
    c2 = ksol.segment(n, p);
    c3 = ksol.tail(m);
    return;
  }
  kr.head(n) = e1;
  if (!e3_is_zero) GtTAdd(e3, &kr);
  SolveReg(kr.data(), e2.data(), c1.data(), c2.data());
  GtMul(c1, &c3);
  if (!e3_is_zero) c3 -= e3;
}

// Solves the scaled Newton system
//   P dx + A'dy + Gt'dzt = bx,  A dx = by,  Gt dx - dzt = bzt     (Gt = W^-1 G, dzt = W dz)
// with the regularised factorisation and iterative refinement on all three
// block rows (ECOS): residuals of the unreduced system, so that the large
// terms Gt'bzt of the reduced right-hand side cannot hide an error in bx.
bool ConeProgramSolver::Workspace::SolveKkt(const Eigen::VectorXd& bxv, const Eigen::VectorXd& byv,
                                            const Eigen::VectorXd& bzt, Eigen::VectorXd* dxo,
                                            Eigen::VectorXd* dyo, Eigen::VectorXd* dzt) {
  const ConeProgram& P = *pr;
  const double bz_norm = bzt.lpNorm<Eigen::Infinity>();
  const double bnorm = std::max(
      {bxv.lpNorm<Eigen::Infinity>(), p > 0 ? byv.lpNorm<Eigen::Infinity>() : 0.0, bz_norm});
  // err: residual of the current solution. A refinement correction is kept only
  // when it lowers the residual: near the optimum the regularised factorisation
  // can make a correction worse, and the better solution before it is the one to
  // return. (The first solve is always taken: refinement may still repair it.)
  double err = kInf;
  for (int it = 0; it <= opt.max_refinement_steps; ++it) {
    // The first solve takes the right-hand side itself, the later ones the residuals.
    if (it == 0)
      InnerSolve(bxv, byv, bzt, bz_norm == 0.0);  // e.g. W^-1 h of a program with h = 0
    else
      InnerSolve(re1, re2, re3, false);
    if (it == 0) {  // the solution so far is zero: the correction is the solution
      tx.swap(c1);
      ty.swap(c2);
      tz.swap(c3);
    } else {
      tx = *dxo + c1;
      ty = *dyo + c2;
      tz = *dzt + c3;
    }
    // Residuals of the exact (unregularised) system: the next right-hand side.
    re1 = bxv;
    if (P.has_quadratic()) {
      Pmul(tx, &tn);
      re1 -= tn;
    }
    if (p > 0) SubtractATransposeTimes(P.A, ty, &re1);
    GtTSub(tz, &re1);
    if (p > 0) {
      re2 = byv;
      SubtractATimes(P.A, tx, &re2);
    }
    if (it == 0 && !opt.use_dense_kkt) {
      // tx = c1 and tz = Gt c1 - bzt with the same product Gt c1 that this
      // residual would recompute: bzt - Gt tx + tz is exactly zero.
      re3.setZero();
    } else {
      GtMul(tx, &re3);
      re3 = bzt - re3 + tz;
    }
    const double e =
        std::max({re1.lpNorm<Eigen::Infinity>(), p > 0 ? re2.lpNorm<Eigen::Infinity>() : 0.0,
                  re3.lpNorm<Eigen::Infinity>()});
    if (opt.verbose) std::fprintf(stderr, "    refine %d: |res| %.3e |rhs| %.3e\n", it, e, bnorm);
    // A correction that is worse (or not finite) is dropped: keep the previous solution.
    if (it > 0 && !(e < err)) break;
    dxo->swap(tx);
    dyo->swap(ty);
    dzt->swap(tz);
    const double previous = err;
    err = e;
    // Accurate enough (ECOS's 1e-14 relative), or converging too slowly to go on.
    if (err <= kRefinementTolerance * (1.0 + bnorm) || (it > 0 && err > 0.5 * previous)) break;
  }
  last_refinement_error = err / (1.0 + bnorm);
  direction_error = std::max(direction_error, last_refinement_error);
  // Failure: a non-finite solution, or a residual no smaller than that of the
  // zero solution (the factorisation has broken down: residuals of 1e19 were
  // seen with a nearly singular Schur complement).
  return AllFinite(*dxo) && AllFinite(*dyo) && AllFinite(*dzt) &&
         (err < bnorm || err <= kRefinementTolerance * (1.0 + bnorm));
}

// ---------------------------------------------------------------------------
ConeProgramSolver::ConeProgramSolver() : ws_(std::make_unique<Workspace>()) {}
ConeProgramSolver::~ConeProgramSolver() = default;

ConeSolverSummary SolveConeProgram(const ConeProgram& program, const ConeSolverOptions& options,
                                   const ConeWarmStart& warm_start) {
  ConeProgramSolver solver;
  return solver.Solve(program, options, warm_start);
}

namespace {

// Shifts u into int K: u += (margin - min eigenvalue) e when the min
// eigenvalue is below margin (CVXOPT uses margin 1 for its cold start).
void ShiftInto(Eigen::VectorXd* u, const ConeLayout& K, double margin) {
  const double e = MinEigen(*u, K);
  if (e < margin) AddIdentity(margin - e, u, K);
}

}  // namespace

ConeSolverSummary ConeProgramSolver::Solve(const ConeProgram& program,
                                           const ConeSolverOptions& options,
                                           const ConeWarmStart& warm_start) {
  std::string why;
  if (!program.IsValid(&why)) throw std::invalid_argument("ConeProgram: " + why);
  if (!options.IsValid(&why)) throw std::invalid_argument("ConeSolverOptions: " + why);
  Workspace& w = *ws_;
  w.Setup(program, options);
  const ConeProgram& P = program;
  const ConeLayout& K = w.K;
  const int n = w.n, p = w.p, m = w.m;
  const bool qp = P.has_quadratic();
  const double nu = K.degree();

  const double resx0 = std::max(1.0, P.c.norm());
  const double resy0 = std::max(1.0, P.b.norm());
  const double resz0 = std::max(1.0, P.h.norm());

  ConeSolverSummary sum;
  auto finish = [&](ConeStatus st, const std::string& msg) {
    sum.status = st;
    sum.message = msg;
    return sum;
  };

  // ---- Initial point (CVXOPT coneqp / conelp), or the warm start. ----
  w.IdentityScaling();
  for (int i = 0; i < m; ++i) w.lambda[i] = 0;  // unused for the identity factorisation
  w.reg_level = 0;
  if (!w.Factor()) return finish(ConeStatus::kNumericalError, "initial KKT factorisation failed");
  // An initial system the tiny regularisation cannot solve (rank-deficient G):
  // refactor at the fallback level and solve again.
  auto initial_solve = [&](Eigen::VectorXd* xo, Eigen::VectorXd* yo, Eigen::VectorXd* zo) {
    if (w.SolveKkt(w.bx, w.by, w.hs, xo, yo, zo)) return true;
    for (int level = w.reg_level + 1; level <= 2; ++level) {
      w.reg_level = level;
      if (w.Factor() && w.SolveKkt(w.bx, w.by, w.hs, xo, yo, zo)) return true;
    }
    return false;
  };
  if (!warm_start.empty()) {
    if (warm_start.x.size() != n) throw std::invalid_argument("ConeWarmStart.x: wrong size");
    w.x = warm_start.x;
    if (warm_start.s.size() == m) {
      w.s = warm_start.s;
    } else {
      w.Gmul(w.x, &w.s);
      w.s = P.h - w.s;
    }
    ShiftInto(&w.s, K, 1e-2);
    if (warm_start.z.size() == m) {
      w.z = warm_start.z;
      ShiftInto(&w.z, K, 1e-2);
    } else {
      w.z = w.e_m;
    }
    if (warm_start.y.size() == p)
      w.y = warm_start.y;
    else
      w.y.setZero();
  } else {
    // Primal: minimise |s|^2/2 (+ x'Px/2 + c'x for coneqp) subject to the constraints.
    w.bx.setZero();
    if (qp) w.bx = -P.c;
    w.hs = P.h;  // W = I: bzt = h
    w.by = P.b;
    if (!initial_solve(&w.x, &w.y, &w.z))
      return finish(ConeStatus::kNumericalError, "initial KKT solve failed");
    w.s = -w.z;  // s = h - G x
    if (!qp) {
      // Dual: minimise |z|^2/2 subject to A'y + G'z + c = 0.
      w.bx = -P.c;
      w.by.setZero();
      w.hs.setZero();
      if (!initial_solve(&w.x1, &w.y, &w.z))
        return finish(ConeStatus::kNumericalError, "initial KKT solve failed");
    }
    const double ap = -MinEigen(w.s, K), ad = -MinEigen(w.z, K);
    if (ap >= -1e-8 * std::max(1.0, w.s.norm())) AddIdentity(1.0 + ap, &w.s, K);
    if (ad >= -1e-8 * std::max(1.0, w.z.norm())) AddIdentity(1.0 + ad, &w.z, K);
  }
  w.tau = 1.0;
  w.kappa = 1.0;

  double tau = 1, kappa = 1;
  StepLength step;
  for (int iter = 0;; ++iter) {
    tau = w.tau;
    kappa = w.kappa;
    // ---- Residuals. ----
    w.GTmul(w.z, &w.rx);
    if (p > 0) w.rx.noalias() += P.A.transpose() * w.y;
    const Eigen::VectorXd& hresx_v = w.rx;  // A'y + G'z
    const double hresx = hresx_v.norm();
    w.Gmul(w.x, &w.rz);
    w.rz += w.s;  // G x + s
    const double hresz = w.rz.norm();
    if (p > 0)
      w.ry.noalias() = P.A * w.x;
    else
      w.ry.resize(0);
    const double hresy = w.ry.norm();
    const double cx = P.c.dot(w.x), by = P.b.dot(w.y), hz = P.h.dot(w.z);
    const double sz = w.s.dot(w.z);
    double pcost, dcost, gap, pres, dres;
    if (qp) {
      w.Pmul(w.x, &w.ublk);
      const double xPx = w.x.dot(w.ublk);
      w.rx += w.ublk + P.c;
      w.ry -= P.b;
      w.rz -= P.h;
      pcost = 0.5 * xPx + cx;
      gap = sz;
      dcost = pcost + w.y.dot(w.ry) + w.z.dot(w.rz) - gap;
      pres = std::max(w.ry.norm() / resy0, w.rz.norm() / resz0);
      dres = w.rx.norm() / resx0;
    } else {
      w.rx += tau * P.c;
      w.ry -= tau * P.b;
      w.rz -= tau * P.h;
      pcost = cx / tau;
      dcost = -(by + hz) / tau;
      gap = sz / (tau * tau);
      pres = std::max(w.ry.norm() / resy0, w.rz.norm() / resz0) / tau;
      dres = w.rx.norm() / resx0 / tau;
    }
    const double rt = kappa + cx + by + hz;
    double relgap = kInf;
    if (pcost < 0)
      relgap = gap / -pcost;
    else if (dcost > 0)
      relgap = gap / dcost;
    sum.iterations = iter;
    sum.primal_objective = pcost;
    sum.dual_objective = dcost;
    sum.gap = gap;
    sum.relative_gap = relgap;
    sum.primal_residual = pres;
    sum.dual_residual = dres;
    if (options.verbose)
      std::fprintf(stderr,
                   "%3d pcost %+.9e dcost %+.9e gap %.2e pres %.2e dres %.2e tau %.2e kap %.2e\n",
                   iter, pcost, dcost, gap, pres, dres, tau, kappa);
    if (!(std::isfinite(pres) && std::isfinite(dres) && std::isfinite(gap)))
      return finish(ConeStatus::kNumericalError, "non-finite iterate");

    // ---- Stopping tests (CVXOPT conelp/coneqp, ECOS). ----
    if (pres <= options.feasibility_tolerance && dres <= options.dual_feasibility_tolerance &&
        (gap <= options.absolute_gap_tolerance || relgap <= options.relative_gap_tolerance)) {
      const double it = qp ? 1.0 : 1.0 / tau;
      sum.x = w.x * it;
      sum.s = w.s * it;
      sum.y = w.y * it;
      sum.z = w.z * it;
      return finish(ConeStatus::kOptimal, "");
    }
    if (!qp && kappa > tau) {
      if (by + hz < 0) {
        const double pinf = hresx / resx0 / -(by + hz);
        if (pinf <= options.feasibility_tolerance) {
          const double sc = 1.0 / -(by + hz);
          sum.y = w.y * sc;
          sum.z = w.z * sc;
          sum.x.setZero(n);
          sum.s.setZero(m);
          // Verify the certificate on the data, independently of the iteration.
          Eigen::VectorXd r = program.DenseG().transpose() * sum.z;
          if (p > 0) r += P.A.transpose() * sum.y;
          sum.certificate_residual = r.norm();
          const double cone = -MinEigen(sum.z, K);
          const double cert_obj = P.b.dot(sum.y) + P.h.dot(sum.z);
          if (cone <= 0 && cert_obj < 0 &&
              sum.certificate_residual <= 10 * options.feasibility_tolerance * resx0)
            return finish(ConeStatus::kPrimalInfeasible, "");
          return finish(ConeStatus::kNumericalError,
                        "infeasibility certificate failed verification");
        }
      }
      if (cx < 0) {
        const double dinf = std::max(hresy / resy0, hresz / resz0) / -cx;
        if (dinf <= options.feasibility_tolerance) {
          const double sc = 1.0 / -cx;
          sum.x = w.x * sc;
          sum.s = w.s * sc;
          sum.y.setZero(p);
          sum.z.setZero(m);
          Eigen::VectorXd gx = program.DenseG() * sum.x + sum.s;
          double r2 = gx.squaredNorm();
          if (p > 0) r2 += (P.A * sum.x).squaredNorm();
          sum.certificate_residual = std::sqrt(r2);
          if (-MinEigen(sum.s, K) <= 0 &&
              sum.certificate_residual <=
                  10 * options.feasibility_tolerance * std::max(resy0, resz0))
            return finish(ConeStatus::kDualInfeasible, "");
          return finish(ConeStatus::kNumericalError,
                        "unboundedness certificate failed verification");
        }
      }
    }
    if (iter >= options.max_iterations) {
      sum.x = w.x / (qp ? 1.0 : tau);
      sum.s = w.s / (qp ? 1.0 : tau);
      sum.y = w.y / (qp ? 1.0 : tau);
      sum.z = w.z / (qp ? 1.0 : tau);
      return finish(ConeStatus::kMaxIterations, "iteration limit reached");
    }

    // ---- Scaling and factorisation. ----
    if (!w.ComputeScaling())
      return finish(ConeStatus::kNumericalError, "iterate left the cone interior");
    if (!step.Reset(w.lambda, K))
      return finish(ConeStatus::kNumericalError, "iterate left the cone interior");
    const double mu = qp ? sz / nu : (sz + tau * kappa) / (nu + 1);
    double dtau = 0, dkappa = 0, sigma = 0, alpha = 0;
    // The search direction at regularisation level `level`; false when a Newton
    // system could not be solved to the accuracy SolveKkt demands.
    auto direction = [&](int level) -> bool {
      w.reg_level = level;
      w.direction_error = 0.0;
      if (!w.Factor()) return false;
      // HSD: the dtau-direction (x1, y1, zt1) solving K [x1; y1; z1] = [-c; b; h].
      double z1norm2 = 0;
      if (!qp) {
        w.bx = -P.c;
        if (w.h_is_zero)
          w.hs.setZero();
        else
          w.ApplyWinv(P.h, &w.hs);  // W^-1 h
        if (!w.SolveKkt(w.bx, P.b, w.hs, &w.x1, &w.y1, &w.z1)) return false;
        z1norm2 = w.z1.squaredNorm();
      }
      w.ApplyWinv(w.rz, &w.vm2);  // W^-1 rz
      ConeProduct(w.lambda, w.lambda, K, &w.lambda_sq);
      for (int pass = 0; pass < 2; ++pass) {
        // d_s: right-hand side of the linearised complementarity lambda o (dst + dzt) = d_s.
        w.ws_s = -w.lambda_sq;
        double dtk = -tau * kappa;
        double f = 1.0;  // factor on the linear residuals: 1 - sigma for the HSD corrector
        if (pass == 1) {
          ConeProduct(w.dsa, w.dza, K, &w.ws_z);
          w.ws_s -= w.ws_z;
          AddIdentity(sigma * mu, &w.ws_s, K);
          dtk += -dtau * dkappa + sigma * mu;
          if (!qp) f = 1.0 - sigma;
        }
        ConeDivide(w.lambda, step.linear_reciprocals(), w.ws_s, K, &w.ws_z);  // lambda \ d_s
        w.bx = -f * w.rx;
        w.by = -f * w.ry;
        w.bz = -f * w.vm2 - w.ws_z;
        if (!w.SolveKkt(w.bx, w.by, w.bz, &w.x2, &w.y2, &w.z2)) return false;
        if (!qp) {
          const double hz2 = w.h_is_zero ? 0.0 : w.hs.dot(w.z2);
          dtau =
              (f * rt + P.c.dot(w.x2) + P.b.dot(w.y2) + hz2 + dtk / tau) / (z1norm2 + kappa / tau);
          w.dx = w.x2 + dtau * w.x1;
          w.dy = w.y2 + dtau * w.y1;
          w.dz = w.z2 + dtau * w.z1;  // scaled: W dz
          dkappa = (dtk - kappa * dtau) / tau;
        } else {
          w.dx = w.x2;
          w.dy = w.y2;
          w.dz = w.z2;
        }
        // ds from the linearised primal rows, G dx + ds = dtau h - f rz, in the
        // original coordinates. (ds = ws_z - dz, its scaled form, carries the Newton
        // system's error multiplied by W, whose entries grow as 1/sqrt(mu) on the
        // inactive rows, into the primal residual; this way the error lands in the
        // complementarity rows instead, which the centring corrects.)
        w.Gmul(w.dx, &w.ds_u);
        w.ds_u = -f * w.rz - w.ds_u;
        if (!qp && !w.h_is_zero) w.ds_u += dtau * P.h;
        w.ApplyWinv(w.ds_u, &w.ds);  // scaled: W^-1 ds
        double amax = std::min(step.Max(w.ds), step.Max(w.dz));
        if (!qp) {
          if (dtau < 0) amax = std::min(amax, -tau / dtau);
          if (dkappa < 0) amax = std::min(amax, -kappa / dkappa);
        }
        if (pass == 0) {
          const double aa = std::min(1.0, amax);
          sigma = std::pow(1.0 - aa, 3);
          w.dsa.swap(w.ds);  // the corrector pass overwrites ds and dz
          w.dza.swap(w.dz);
        } else {
          alpha = std::min(1.0, options.step_fraction * amax);
        }
      }
      return std::isfinite(dtau) && std::isfinite(dkappa);
    };
    // The tiny static regularisation first (accurate directions); when its
    // Newton systems cannot be refined (a nearly singular block or Schur
    // complement: coincident contacts, a zero Jacobian row, a block whose
    // variables only the equalities fix) or its direction stalls, the larger
    // fallback regularisation, whose error the refinement removes.
    // Levels: 0 static delta; 1 the same plus a regularised Schur complement;
    // 2 the fallback delta (and the Schur regularisation). The first level whose
    // Newton systems all solve (SolveKkt) to 1e-6 and whose step does not stall
    // is used; otherwise the most accurate moving one (a stall is reported below).
    constexpr int kLevels = 3;
    int best = -1, last = -1;
    double best_err = kInf;
    bool best_moves = false;
    for (int level = 0; level < kLevels; ++level) {
      last = level;
      if (!direction(level)) continue;
      const double e = w.direction_error;
      const bool moves = alpha >= options.min_step;
      if (options.verbose)
        std::fprintf(stderr, "  level %d: direction error %.2e, sigma %.2e, step %.3e\n", level, e,
                     sigma, alpha);
      // 1e-6: far above the errors of a healthy factorisation (<= 1e-9 seen),
      // far below those of a broken one (>= 1e-2 seen).
      if (moves && e <= 1e-6) {
        best = level;
        break;
      }
      if ((moves && !best_moves) || (moves == best_moves && e < best_err)) {
        best = level;
        best_err = e;
        best_moves = moves;
      }
    }
    if (best < 0) return finish(ConeStatus::kNumericalError, "KKT solve failed");
    if (best != last && !direction(best))
      return finish(ConeStatus::kNumericalError, "KKT solve failed");
    if (!(alpha >= options.min_step)) {
      sum.x = w.x / (qp ? 1.0 : tau);
      sum.s = w.s / (qp ? 1.0 : tau);
      sum.y = w.y / (qp ? 1.0 : tau);
      sum.z = w.z / (qp ? 1.0 : tau);
      sum.iterations = iter + 1;
      return finish(ConeStatus::kNumericalError, "step length below min_step (stalled)");
    }
    // ---- Update (unscale the directions). ----
    w.s += alpha * w.ds_u;
    w.ApplyWinv(w.dz, &w.vm);
    w.z += alpha * w.vm;
    w.x += alpha * w.dx;
    w.y += alpha * w.dy;
    if (!qp) {
      w.tau += alpha * dtau;
      w.kappa += alpha * dkappa;
    }
  }
}

}  // namespace bigrasp::gfo
