#pragma once

// The constraint matrix G of a ConeProgram and its scaled form W^-1 G stored
// block by block, and the products with them and with P. The rows of block k
// (in ascending order) form a column-major cnt_k x (n_k + ng) matrix: the
// block's columns, then the globals' (column stride an even row count, a zero
// pad row when cnt_k is odd); k = num_blocks holds the rows without a block.
// Column-major, so that a block's columns are contiguous: the products run down
// them two rows at a time, and the factorisation copies them whole.

#include <Eigen/Core>
#include <cstddef>
#include <type_traits>
#include <vector>

#include "bigrasp/gfo/cone_program.h"
#include "cone_algebra.h"
#include "nesterov_todd_scaling.h"

namespace bigrasp::gfo::internal {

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
  Pair xbp[NB > 0 ? NB : kMaxConeBlockSize], xgp[NG > 0 ? NG : kMaxConeGlobals];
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
  Pair acc[NB > 0 ? NB : kMaxConeBlockSize], accg[NG > 0 ? NG : kMaxConeGlobals];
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

class BlockOperators {
 public:
  void Setup(const ConeProgram& program, const ConeLayout& K);
  // The scaled rows W^-1 G for the scaling W.
  void ScaleRows(const NesterovToddScaling& W);

  void MultiplyG(const Eigen::VectorXd& x, Eigen::VectorXd* out) const {  // out = G x
    RowsMul(G_, x, out);
  }
  void MultiplyGTranspose(const Eigen::VectorXd& z, Eigen::VectorXd* out) const {  // out = G'z
    out->setZero();
    RowsTAdd<false>(G_, z, out);
  }
  void MultiplyScaledG(const Eigen::VectorXd& x, Eigen::VectorXd* out) const {  // out = Gt x
    RowsMul(scaled_G_, x, out);
  }
  void AddScaledGTranspose(const Eigen::VectorXd& z, Eigen::VectorXd* out) const {  // += Gt'z
    RowsTAdd<false>(scaled_G_, z, out);
  }
  void SubtractScaledGTranspose(const Eigen::VectorXd& z, Eigen::VectorXd* out) const {  // -=
    RowsTAdd<true>(scaled_G_, z, out);
  }
  void MultiplyP(const Eigen::VectorXd& x, Eigen::VectorXd* out) const;  // out = P x

  const ConeProgram& program() const { return *program_; }
  int num_blocks() const { return nb_; }
  int num_block_vars() const { return nbv_; }
  int num_globals() const { return ng_; }
  // The size of every block, or 0 when they differ.
  int uniform_block_size() const { return uniform_block_size_; }
  int block_offset(int k) const { return boff_[k]; }  // index of x_k's first variable
  int row_count(int k) const { return brow_ptr_[k + 1] - brow_ptr_[k]; }
  const int* rows(int k) const { return brow_.data() + brow_ptr_[k]; }  // ascending
  int column_stride(int k) const { return ld_[k]; }
  const double* scaled_rows(int k) const { return scaled_G_.data() + off_[k]; }  // W^-1 G

 private:
  // out = M x and out += M' z (-= for kSubtract) for M = G_ or scaled_G_.
  void RowsMul(const std::vector<double>& C, const Eigen::VectorXd& xv, Eigen::VectorXd* out) const;
  template <bool kSubtract>
  void RowsTAdd(const std::vector<double>& C, const Eigen::VectorXd& zv,
                Eigen::VectorXd* out) const;

  const ConeProgram* program_ = nullptr;
  const ConeLayout* K_ = nullptr;
  int nb_ = 0, nbv_ = 0, ng_ = 0;
  int uniform_block_size_ = 0;
  std::vector<int> boff_;      // block offsets
  std::vector<int> brow_ptr_;  // CSR: rows of each block
  std::vector<int> brow_;
  std::vector<double> G_, scaled_G_;
  std::vector<size_t> off_;    // start of block k's matrix
  std::vector<int> ld_;        // column stride of block k: its row count rounded up to even
  std::vector<int> num_lin_;   // linear rows of block k (they precede its cone rows)
  std::vector<int> row_cone_;  // cone of row r, or -1 for a linear row
};

inline void BlockOperators::RowsMul(const std::vector<double>& C, const Eigen::VectorXd& xv,
                                    Eigen::VectorXd* out) const {
  const ConeProgram& P = *program_;
  double* o = out->data();
  const double* xg = xv.data() + nbv_;
  for (int k = 0; k <= nb_; ++k) {  // k = nb_: the rows without a block
    const int nk = k < nb_ ? P.block_sizes[k] : 0;
    const double* xb = xv.data() + (k < nb_ ? boff_[k] : 0);
    const int* rows = brow_.data() + brow_ptr_[k];
    const int cnt = brow_ptr_[k + 1] - brow_ptr_[k];
    if (cnt == 0) continue;
    const double* Ck = C.data() + off_[k];
    DispatchShape(nk, ng_, [&](auto nb_c, auto ng_c) {
      ColumnsMulBlock<decltype(nb_c)::value, decltype(ng_c)::value>(Ck, cnt, ld_[k], rows, xb, xg,
                                                                    nk, ng_, o);
    });
  }
}

template <bool kSubtract>
inline void BlockOperators::RowsTAdd(const std::vector<double>& C, const Eigen::VectorXd& zv,
                                     Eigen::VectorXd* out) const {
  const ConeProgram& P = *program_;
  double* o = out->data();
  const double* z = zv.data();
  double og[kMaxConeGlobals] = {};
  double unused[kMaxConeBlockSize];
  for (int k = 0; k <= nb_; ++k) {  // k = nb_: the rows without a block
    const int nk = k < nb_ ? P.block_sizes[k] : 0;
    double* ob = k < nb_ ? o + boff_[k] : unused;
    const int* rows = brow_.data() + brow_ptr_[k];
    const int cnt = brow_ptr_[k + 1] - brow_ptr_[k];
    if (cnt == 0) continue;
    const double* Ck = C.data() + off_[k];
    DispatchShape(nk, ng_, [&](auto nb_c, auto ng_c) {
      ColumnsTAddBlock<decltype(nb_c)::value, decltype(ng_c)::value, kSubtract>(
          Ck, cnt, ld_[k], rows, z, nk, ng_, ob, og);
    });
  }
  for (int g = 0; g < ng_; ++g) o[nbv_ + g] += kSubtract ? -og[g] : og[g];
}

inline void BlockOperators::MultiplyP(const Eigen::VectorXd& xv, Eigen::VectorXd* out) const {
  const ConeProgram& P = *program_;
  out->setZero();
  if (!P.P_blocks.empty())
    for (int k = 0; k < nb_; ++k)
      out->segment(boff_[k], P.block_sizes[k]).noalias() =
          P.P_blocks[k] * xv.segment(boff_[k], P.block_sizes[k]);
  if (P.P_globals.size() > 0) out->tail(ng_).noalias() = P.P_globals * xv.tail(ng_);
}

}  // namespace bigrasp::gfo::internal
