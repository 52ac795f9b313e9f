#include "block_operators.h"

namespace bigrasp::gfo::internal {

void BlockOperators::Setup(const ConeProgram& program, const ConeLayout& K) {
  program_ = &program;
  K_ = &K;
  const int m = program.num_rows();
  nb_ = program.num_blocks();
  nbv_ = program.num_block_vars();
  ng_ = program.num_globals;
  boff_.assign(nb_ + 1, 0);
  uniform_block_size_ = nb_ > 0 ? program.block_sizes[0] : 0;
  for (int bs : program.block_sizes)
    if (bs != uniform_block_size_) uniform_block_size_ = 0;
  for (int k = 0; k < nb_; ++k) boff_[k + 1] = boff_[k] + program.block_sizes[k];
  brow_ptr_.assign(nb_ + 2, 0);  // last bucket: rows without a block
  for (int r = 0; r < m; ++r) {
    const int k = program.row_block[r] >= 0 ? program.row_block[r] : nb_;
    ++brow_ptr_[k + 1];
  }
  for (int k = 0; k <= nb_; ++k) brow_ptr_[k + 1] += brow_ptr_[k];
  brow_.assign(m, 0);
  std::vector<int> fill(brow_ptr_.begin(), brow_ptr_.end() - 1);
  for (int r = 0; r < m; ++r) {
    const int k = program.row_block[r] >= 0 ? program.row_block[r] : nb_;
    brow_[fill[k]++] = r;
  }
  // Columns of even length (a zero row pads an odd count) so that the row
  // products can take the rows two at a time.
  off_.assign(nb_ + 2, 0);
  ld_.assign(nb_ + 1, 0);
  num_lin_.assign(nb_ + 1, 0);
  for (int k = 0; k <= nb_; ++k) {
    const int cnt = brow_ptr_[k + 1] - brow_ptr_[k], nk = k < nb_ ? program.block_sizes[k] : 0;
    ld_[k] = cnt + (cnt & 1);
    off_[k + 1] = off_[k] + static_cast<size_t>(ld_[k]) * (nk + ng_);
    for (int t = brow_ptr_[k]; t < brow_ptr_[k + 1]; ++t)
      if (brow_[t] < K.l) ++num_lin_[k];
  }
  G_.assign(off_[nb_ + 1], 0.0);
  for (int k = 0; k <= nb_; ++k) {
    const int t0 = brow_ptr_[k], cnt = brow_ptr_[k + 1] - t0, ld = ld_[k];
    const int nk = k < nb_ ? program.block_sizes[k] : 0;
    double* C = G_.data() + off_[k];
    for (int t = 0; t < cnt; ++t) {
      const int r = brow_[t0 + t];
      for (int i = 0; i < nk; ++i) C[static_cast<size_t>(i) * ld + t] = program.G_block(r, i);
      for (int g = 0; g < ng_; ++g)
        C[static_cast<size_t>(nk + g) * ld + t] = program.G_global(r, g);
    }
  }
  scaled_G_ = G_;
  row_cone_.assign(m, -1);
  for (size_t j = 0; j < K.size.size(); ++j)
    for (int i = 0; i < K.size[j]; ++i) row_cone_[K.offset[j] + i] = static_cast<int>(j);
}

// Block by block: a block's linear rows (they come first, its rows being
// ascending) scaled by 1/d; each cone's rows, consecutive in the block,
// transformed as one piece of every column (NesterovToddScaling::ApplyWinv's
// formula).
void BlockOperators::ScaleRows(const NesterovToddScaling& W) {
  const ConeProgram& P = *program_;
  const ConeLayout& K = *K_;
  const Eigen::VectorXd& lin_dinv = W.linear_dinv();
  const Eigen::VectorXd& beta_inv = W.beta_inv();
  const Eigen::VectorXd& wbar = W.wbar();
  for (int k = 0; k <= nb_; ++k) {
    const int t0 = brow_ptr_[k], cnt = brow_ptr_[k + 1] - t0, ld = ld_[k], nl = num_lin_[k];
    const int nc = (k < nb_ ? P.block_sizes[k] : 0) + ng_;
    const double* C0 = G_.data() + off_[k];
    double* C = scaled_G_.data() + off_[k];
    for (int t = 0; t < nl; ++t) {
      const double inv = lin_dinv[brow_[t0 + t]];
      for (int c = 0; c < nc; ++c)
        C[static_cast<size_t>(c) * ld + t] = C0[static_cast<size_t>(c) * ld + t] * inv;
    }
    for (int t = nl; t < cnt;) {
      const int j = row_cone_[brow_[t0 + t]];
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

}  // namespace bigrasp::gfo::internal
