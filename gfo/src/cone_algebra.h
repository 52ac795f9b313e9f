#pragma once

// The algebra of the cone K = R+^l x Q^{q_1} x ... x Q^{q_N} of a ConeProgram
// (Vandenberghe 2010, sec. 2): its layout in an m-vector, the identity element
// e, the Jordan product u o v and its inverse, the minimum eigenvalue, and the
// largest step to the boundary. A second-order cone Q^q holds
// u = (u0, u1) with u0 >= ||u1||; its identity is (1, 0) and its eigenvalues
// are u0 +- ||u1||.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace bigrasp::gfo::internal {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// Layout of K in an m-vector: the l linear rows first, then the cones in order.
struct ConeLayout {
  int l = 0;
  std::vector<int> offset;  // first row of each cone
  std::vector<int> size;
  int m = 0;
  int degree() const { return l + static_cast<int>(size.size()); }
};

inline ConeLayout MakeLayout(int num_linear, const std::vector<int>& cone_sizes) {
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

// det(u) = u0^2 - |u1|^2 of a cone piece, computed as (u0 - |u1|)(u0 + |u1|)
// without cancellation.
inline double SocDet(const double* u, int q) {
  double n2 = 0;
  for (int i = 1; i < q; ++i) n2 += u[i] * u[i];
  const double n = std::sqrt(n2);
  return (u[0] - n) * (u[0] + n);
}

// The smallest eigenvalue of u over all cone pieces (> 0 iff u in int K).
inline double MinEigen(const Eigen::VectorXd& u, const ConeLayout& K) {
  double e = kInf;
  for (int i = 0; i < K.l; ++i) e = std::min(e, u[i]);
  for (size_t j = 0; j < K.size.size(); ++j) {
    const int o = K.offset[j], q = K.size[j];
    e = std::min(e, u[o] - u.segment(o + 1, q - 1).norm());
  }
  return e;
}

// u += a e.
inline void AddIdentity(double a, Eigen::VectorXd* u, const ConeLayout& K) {
  for (int i = 0; i < K.l; ++i) (*u)[i] += a;
  for (int o : K.offset) (*u)[o] += a;
}

// Shifts u into int K: u += (margin - min eigenvalue) e when the min
// eigenvalue is below margin.
inline void ShiftInto(Eigen::VectorXd* u, const ConeLayout& K, double margin) {
  const double e = MinEigen(*u, K);
  if (e < margin) AddIdentity(margin - e, u, K);
}

// w = u o v (Jordan product): u_i v_i on the linear rows, (u'v, u0 v1 + v0 u1)
// on a cone.
inline void ConeProduct(const Eigen::VectorXd& u, const Eigen::VectorXd& v, const ConeLayout& K,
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
// reciprocals of lambda's linear entries (StepToBoundary has them), so that
// those rows multiply.
inline void ConeDivide(const Eigen::VectorXd& lambda, const double* lin_inv,
                       const Eigen::VectorXd& v, const ConeLayout& K, Eigen::VectorXd* x) {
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

// Largest step alpha with u + alpha d in K for u in int K (Vandenberghe 2010,
// sec. on step length: the SOC part maps u to a multiple of e first), for many
// directions d from the same point u (the scaled point lambda of one
// iteration): the parts that depend on u only are computed once, in Reset.
class StepToBoundary {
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
  std::vector<double> inv_;   // 1 / u_i, linear rows
  std::vector<double> ubar_;  // u / sqrt(det u) per cone (linear part unused)
  std::vector<double> w_;     // sqrt(det u) per cone
  std::vector<double> winv_;  // 1 / w_
  std::vector<double> c1_;    // 1 / (1 + ubar_0) per cone
};

}  // namespace bigrasp::gfo::internal
