#pragma once

// Small dense kernels of the cone solver: the Householder QR that gives a
// block's triangular factor R (R'R = M'M, so the normal matrix is never
// formed), triangular solves with it, the LU of the few-row Schur complement,
// and products with the dense equality matrix A. Sizes here are at most a few
// dozen rows and kRStride columns, so the kernels are plain loops (general
// library kernels spend more on blocking and dispatch than on the arithmetic)
// and the common shapes are compile-time constants.

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "bigrasp/gfo/cone_program.h"

namespace bigrasp::gfo::internal {

// Row stride of a block's R: its block variables, then the globals.
inline constexpr int kRStride = kMaxConeBlockSize + kMaxConeGlobals;

// Solves R11' u = r in place (R11 = leading nb x nb of R), strided r. dinv:
// the reciprocals of R's diagonal (a multiplication has a third of a
// division's latency, and these short solves are chains of them).
inline void SolveR11T(const double* R, const double* dinv, int nb, double* r, int stride) {
  for (int i = 0; i < nb; ++i) {
    double v = r[i * stride];
    for (int k = 0; k < i; ++k) v -= R[k * kRStride + i] * r[k * stride];
    r[i * stride] = v * dinv[i];
  }
}

// Solves R11 x = r in place.
inline void SolveR11(const double* R, const double* dinv, int nb, double* r) {
  for (int i = nb - 1; i >= 0; --i) {
    double v = r[i];
    for (int k = i + 1; k < nb; ++k) v -= R[i * kRStride + k] * r[k];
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

// R (nc x nc, row-major, stride kRStride, upper triangular, positive diagonal) of
// the QR factorisation of the column-major rows x nc matrix M (overwritten):
// R'R = M'M. Householder reflections: one square root per column, where adding
// the rows one by one with Givens rotations takes one (and two divisions) per
// row and column; the two R agree to rounding.
inline void HouseholderR(double* M, int rows, int nc, double* R) {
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
    for (int c = 0; c < j; ++c) R[j * kRStride + c] = 0.0;
    R[j * kRStride + j] = flip * diag;
    for (int k = j + 1; k < nc; ++k)
      R[j * kRStride + k] = flip * M[static_cast<size_t>(k) * rows + j];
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
      for (int c = 0; c < j; ++c) R[j * kRStride + c] = 0.0;
      R[j * kRStride + j] = flip * diag[q];
      for (int k = j + 1; k < NC; ++k) R[j * kRStride + k] = flip * A(j, k);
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

inline void SubtractATransposeTimes(const Eigen::MatrixXd& A, const Eigen::VectorXd& y,
                                    Eigen::VectorXd* out) {
  if (A.rows() == 6) return SubtractATransposeTimesP<6>(A, y, out);
  SubtractATransposeTimesP<0>(A, y, out);
}

inline void SubtractATimes(const Eigen::MatrixXd& A, const Eigen::VectorXd& x,
                           Eigen::VectorXd* out) {
  if (A.rows() == 6) return SubtractATimesP<6>(A, x, out);
  SubtractATimesP<0>(A, x, out);
}

}  // namespace bigrasp::gfo::internal
