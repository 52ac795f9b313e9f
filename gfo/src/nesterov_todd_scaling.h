#pragma once

// Nesterov-Todd scaling of a primal-dual pair (s, z) in int K (Vandenberghe
// 2010, sec. 4): the block-diagonal W with W z = W^-1 s = lambda, the scaled
// point at which the Newton systems are linearised.
//   linear row i:  W = d_i = sqrt(s_i / z_i), lambda_i = sqrt(s_i z_i);
//   cone j:        W = beta [w0, w1'; w1, I + w1 w1'/(1 + w0)] (the hyperbolic
//                  Householder form, wbar = (w0, w1) with det(wbar) = 1),
//                  W^-1 = (1/beta) [w0, -w1'; -w1, I + w1 w1'/(1 + w0)].

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "cone_algebra.h"

namespace bigrasp::gfo::internal {

class NesterovToddScaling {
 public:
  void Resize(const ConeLayout& K) {
    K_ = &K;
    lin_dinv_.resize(K.l);
    beta_.resize(K.size.size());
    beta_inv_.resize(K.size.size());
    wbar_.resize(K.m);
    lambda_.resize(K.m);
  }

  // W = I (the initial point's systems); lambda = 0, unused until Compute.
  void SetIdentity() {
    lin_dinv_.setOnes();
    beta_.setOnes();
    beta_inv_.setOnes();
    wbar_.setZero();
    for (int o : K_->offset) wbar_[o] = 1.0;
    lambda_.setZero();
  }

  // The scaling point of (s, z) and lambda = W z; false when (s, z) is not in int K.
  bool Compute(const Eigen::VectorXd& s, const Eigen::VectorXd& z) {
    const ConeLayout& K = *K_;
    for (int i = 0; i < K.l; ++i)
      if (!(s[i] > 0 && z[i] > 0)) return false;
    for (int i = 0; i < K.l; ++i) {
      const double d = std::sqrt(s[i] / z[i]);
      lin_dinv_[i] = 1.0 / d;
      lambda_[i] = std::sqrt(s[i] * z[i]);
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
      wbar_[o] = (s[o] / sn + z[o] / zn) / (2 * gamma);
      for (int i = 1; i < q; ++i) wbar_[o + i] = (s[o + i] / sn - z[o + i] / zn) / (2 * gamma);
      beta_[j] = std::sqrt(sn / zn);
      beta_inv_[j] = 1.0 / beta_[j];
      // lambda = W z on this cone.
      double w1z1 = 0;
      for (int i = 1; i < q; ++i) w1z1 += wbar_[o + i] * z[o + i];
      const double z0 = z[o], c = z0 + w1z1 / (1.0 + wbar_[o]);
      lambda_[o] = beta_[j] * (wbar_[o] * z0 + w1z1);
      for (int i = 1; i < q; ++i) lambda_[o + i] = beta_[j] * (z[o + i] + c * wbar_[o + i]);
    }
    return true;
  }

  // out = W^-1 v.
  void ApplyWinv(const Eigen::VectorXd& v, Eigen::VectorXd* out) const {
    const ConeLayout& K = *K_;
    for (int i = 0; i < K.l; ++i) (*out)[i] = v[i] * lin_dinv_[i];
    for (size_t j = 0; j < K.size.size(); ++j) {
      const int o = K.offset[j], q = K.size[j];
      double w1v1 = 0;
      for (int i = 1; i < q; ++i) w1v1 += wbar_[o + i] * v[o + i];
      const double v0 = v[o], c = -v0 + w1v1 / (1.0 + wbar_[o]);
      const double ib = beta_inv_[j];
      (*out)[o] = (wbar_[o] * v0 - w1v1) * ib;
      for (int i = 1; i < q; ++i) (*out)[o + i] = (v[o + i] + c * wbar_[o + i]) * ib;
    }
  }

  const ConeLayout& layout() const { return *K_; }
  const Eigen::VectorXd& lambda() const { return lambda_; }
  const Eigen::VectorXd& linear_dinv() const { return lin_dinv_; }  // 1 / d_i
  const Eigen::VectorXd& beta_inv() const { return beta_inv_; }     // 1 / beta_j
  const Eigen::VectorXd& wbar() const { return wbar_; }  // (w0, w1) per cone; linear part unused

 private:
  const ConeLayout* K_ = nullptr;
  Eigen::VectorXd lin_dinv_;  // linear rows: 1 / d_i, so that W^-1 multiplies
  Eigen::VectorXd beta_;      // per cone
  Eigen::VectorXd beta_inv_;  // 1 / beta
  Eigen::VectorXd wbar_;      // m (linear part unused)
  Eigen::VectorXd lambda_;    // m
};

}  // namespace bigrasp::gfo::internal
