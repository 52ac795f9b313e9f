#include "bigrasp/gfo/grasp_quality.h"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <queue>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "bigrasp/gfo/internal/math_constants.h"

// qhull's reentrant C API; its headers define macros (True, False, FORALLfacets), so they
// come last and only into this file.
extern "C" {
#include <libqhull_r/libqhull_r.h>
#include <libqhull_r/poly_r.h>
}

namespace bigrasp::gfo {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
using bigrasp::internal::kPi;

/// Singular values below kRankRelTol * (largest) count as zero when deciding whether a point
/// set spans its space. The wrench coordinates are O(1) (unit normal force, torques over L),
/// exact zeros (a pinch's torsion row) come out below 1e-16 and genuine directions above 1e-6.
constexpr double kRankRelTol = 1e-10;
/// The origin is strictly inside a hull when every facet is farther than kInsideRelTol *
/// (largest point norm): qhull's facet offsets carry round-off of order 1e-15 of the
/// coordinates, times its merge tolerance (a few DISTround), so 1e-9 is far above it.
constexpr double kInsideRelTol = 1e-9;

/// One qhull run, freed on destruction; error text from qhull is captured, not printed.
class QhullRun {
 public:
  QhullRun() {
    err_ = open_memstream(&err_text_, &err_size_);
    qh_zero(&qh_, err_);
  }
  ~QhullRun() {
    qh_freeqhull(&qh_, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(&qh_, &curlong, &totlong);
    if (err_ != nullptr) std::fclose(err_);
    std::free(err_text_);
  }
  QhullRun(const QhullRun&) = delete;
  QhullRun& operator=(const QhullRun&) = delete;

  /// Runs qhull on `dim`-dimensional points (column-major, dim x n); true on success.
  bool Run(int dim, int n, std::vector<double>* coords, const std::string& command) {
    std::vector<char> cmd(command.begin(), command.end());
    cmd.push_back('\0');
    const int code = qh_new_qhull(&qh_, dim, n, coords->data(), False, cmd.data(), nullptr,
                                  err_ != nullptr ? err_ : stderr);
    return code == 0;
  }
  qhT* qh() { return &qh_; }
  /// The first line qhull wrote to its error stream (empty if none).
  std::string ErrorLine() {
    if (err_ == nullptr) return "qhull failed";
    std::fflush(err_);
    std::string text(err_text_ != nullptr ? err_text_ : "", err_size_);
    const size_t start = text.find_first_not_of("\n ");
    if (start == std::string::npos) return "qhull failed";
    const size_t end = text.find('\n', start);
    return text.substr(start, end == std::string::npos ? std::string::npos : end - start);
  }

 private:
  qhT qh_;
  FILE* err_ = nullptr;
  char* err_text_ = nullptr;
  size_t err_size_ = 0;
};

/// Facets of a full-dimensional hull: unit outward normals and offsets (normal . x + offset
/// = 0 on the facet, < 0 inside).
struct Hull {
  Eigen::MatrixXd normals;  // d x facets
  Eigen::VectorXd offsets;
  double volume = 0.0;
  std::vector<int> vertices;  // column indices of the input points
};

/// Convex hull of the columns of `points` (d x n, full affine rank d >= 2).
bool ComputeHull(const Eigen::MatrixXd& points, bool want_volume, Hull* hull, std::string* why) {
  const int d = static_cast<int>(points.rows());
  const int n = static_cast<int>(points.cols());
  std::vector<double> coords(points.data(), points.data() + points.size());
  QhullRun run;
  if (!run.Run(d, n, &coords, want_volume ? "qhull FA" : "qhull")) {
    *why = run.ErrorLine();
    return false;
  }
  qhT* qh = run.qh();
  hull->normals.resize(d, qh->num_facets);
  hull->offsets.resize(qh->num_facets);
  int f = 0;
  facetT* facet;
  FORALLfacet_(qh->facet_list) {
    if (f >= qh->num_facets) break;
    for (int k = 0; k < d; ++k) hull->normals(k, f) = facet->normal[k];
    hull->offsets(f) = facet->offset;
    ++f;
  }
  hull->normals.conservativeResize(d, f);
  hull->offsets.conservativeResize(f);
  hull->volume = want_volume ? qh->totvol : kNaN;
  hull->vertices.clear();
  vertexT* vertex;
  FORALLvertex_(qh->vertex_list) { hull->vertices.push_back(qh_pointid(qh, vertex->point)); }
  return true;
}

/// Affine rank of the columns of `points` and an orthonormal basis of their span about the
/// centroid.
int AffineRank(const Eigen::MatrixXd& points, Eigen::MatrixXd* basis, Eigen::VectorXd* centroid) {
  *centroid = points.rowwise().mean();
  const Eigen::MatrixXd centred = points.colwise() - *centroid;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeThinU);
  const Eigen::VectorXd& s = svd.singularValues();
  const double scale = std::max(points.cwiseAbs().maxCoeff(), 1e-300);
  int rank = 0;
  while (rank < s.size() && s(rank) > kRankRelTol * scale * std::sqrt(double(points.cols())))
    ++rank;
  *basis = svd.matrixU().leftCols(rank);
  return rank;
}

/// The columns of `points` that are vertices of their convex hull, in any dimension of the
/// affine span. When qhull cannot decide (a nearly flat set) every point is kept: a superset
/// of the vertices spans the same hull.
Eigen::MatrixXd HullVertices(const Eigen::MatrixXd& points) {
  if (points.cols() <= 1) return points;
  Eigen::MatrixXd basis;
  Eigen::VectorXd centroid;
  const int r = AffineRank(points, &basis, &centroid);
  if (r == 0) return points.leftCols(1);
  const Eigen::MatrixXd local = basis.transpose() * (points.colwise() - centroid);
  if (r == 1) {
    Eigen::Index lo = 0, hi = 0;
    local.row(0).minCoeff(&lo);
    local.row(0).maxCoeff(&hi);
    Eigen::MatrixXd out(points.rows(), lo == hi ? 1 : 2);
    out.col(0) = points.col(lo);
    if (lo != hi) out.col(1) = points.col(hi);
    return out;
  }
  Hull hull;
  std::string why;
  if (!ComputeHull(local, false, &hull, &why)) return points;
  Eigen::MatrixXd out(points.rows(), static_cast<Eigen::Index>(hull.vertices.size()));
  for (size_t v = 0; v < hull.vertices.size(); ++v) out.col(v) = points.col(hull.vertices[v]);
  return out;
}

/// Vertices of {x : A x <= b} (bounded, x0 strictly inside) by qhull's halfspace
/// intersection ('H'). Returns false with *why set when qhull fails or the set is unbounded.
bool HalfspaceVertices(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                       const Eigen::VectorXd& x0, Eigen::MatrixXd* vertices, std::string* why) {
  const int d = static_cast<int>(A.cols());
  const int m = static_cast<int>(A.rows());
  // qhull's halfspace rows are [normal, offset] with normal . x + offset <= 0.
  std::vector<double> coords(static_cast<size_t>((d + 1) * m));
  for (int i = 0; i < m; ++i) {
    for (int k = 0; k < d; ++k) coords[(d + 1) * i + k] = A(i, k);
    coords[(d + 1) * i + d] = -b(i);
  }
  std::ostringstream cmd;
  cmd.precision(17);
  cmd << "qhull H";
  for (int k = 0; k < d; ++k) cmd << (k ? "," : "") << x0(k);
  QhullRun run;
  if (!run.Run(d + 1, m, &coords, cmd.str())) {
    *why = run.ErrorLine();
    return false;
  }
  qhT* qh = run.qh();
  std::vector<Eigen::VectorXd> found;
  facetT* facet;
  FORALLfacet_(qh->facet_list) {
    // Each facet of the dual hull is one vertex of the intersection; a facet through or
    // beyond the dual origin is a vertex at infinity.
    if (facet->offset > -1e-12) {
      *why = "unbounded";
      return false;
    }
    Eigen::VectorXd x(d);
    for (int k = 0; k < d; ++k) x(k) = x0(k) - facet->normal[k] / facet->offset;
    found.push_back(x);
  }
  vertices->resize(d, static_cast<Eigen::Index>(found.size()));
  for (size_t v = 0; v < found.size(); ++v) vertices->col(v) = found[v];
  return true;
}

/// Epsilon of conv(points) about the origin: the smallest facet distance, or -1 when the
/// origin is not strictly inside (including a flat set). *volume gets the hull's volume (0
/// for a flat set). Returns false with *why when qhull fails on a full-rank set.
bool Epsilon(const Eigen::MatrixXd& points, double* epsilon, double* volume, std::string* why) {
  *epsilon = -1.0;
  if (volume != nullptr) *volume = 0.0;
  const int d = static_cast<int>(points.rows());
  if (points.cols() < d + 1) return true;
  Eigen::MatrixXd basis;
  Eigen::VectorXd centroid;
  if (AffineRank(points, &basis, &centroid) < d) return true;
  Hull hull;
  if (!ComputeHull(points, volume != nullptr, &hull, why)) return false;
  if (volume != nullptr) *volume = hull.volume;
  const double scale = points.colwise().norm().maxCoeff();
  const double distance = -hull.offsets.maxCoeff();  // min over facets of -offset
  *epsilon = distance > kInsideRelTol * scale ? distance : -1.0;
  return true;
}

/// Vertices of sum_i conv(sets[i]), one qhull pruning per step. False with *why when a step
/// would hand more than max_points candidates to qhull.
bool MinkowskiSumVertices(const std::vector<Eigen::MatrixXd>& sets, int max_points,
                          Eigen::MatrixXd* sum, std::string* why) {
  Eigen::MatrixXd current = Eigen::MatrixXd::Zero(6, 1);
  for (size_t i = 0; i < sets.size(); ++i) {
    const Eigen::MatrixXd& add = sets[i];
    const double count = double(current.cols()) * double(add.cols());
    if (count > max_points) {
      std::ostringstream msg;
      msg << "Minkowski sum step " << i << " needs " << count << " points, more than "
          << max_points;
      *why = msg.str();
      return false;
    }
    Eigen::MatrixXd candidates(6, current.cols() * add.cols());
    for (Eigen::Index a = 0; a < current.cols(); ++a)
      for (Eigen::Index b = 0; b < add.cols(); ++b)
        candidates.col(a * add.cols() + b) = current.col(a) + add.col(b);
    current = HullVertices(candidates);
  }
  *sum = std::move(current);
  return true;
}

/// Vertex data of one set of a Minkowski sum, for support-function bounds.
struct SupportSet {
  Eigen::MatrixXd v;      // 6 x m vertices
  Eigen::VectorXd norms;  // |v_j|
};

/// A cell of the cube-sphere: directions x / |x| for x on face (axis, sign) of the cube
/// [-1, 1]^6 with the other five coordinates in [lo, hi].
struct Cell {
  double lower = 0.0;  // lower bound of h over the cell's directions
  int axis = 0;
  double sign = 1.0;
  Eigen::Matrix<double, 5, 1> lo, hi;
  bool operator>(const Cell& o) const { return lower > o.lower; }
};

Eigen::Matrix<double, 6, 1> CubePoint(const Cell& cell, const Eigen::Matrix<double, 5, 1>& y) {
  Eigen::Matrix<double, 6, 1> x;
  for (int k = 0, j = 0; k < 6; ++k) x(k) = k == cell.axis ? cell.sign : y(j++);
  return x;
}

/// Evaluates h(c) = sum_i max_j c . v_ij at the cell's centre direction c (returned in
/// *at_centre) and the lower bound sum_i max_j |v_ij| cos(angle(c, v_ij) + rho) over the cell,
/// rho the largest angle between c and a corner (the cap of radius rho is convex, so it
/// contains the cell when it contains the corners).
void Bound(const std::vector<SupportSet>& sets, Cell* cell, double* at_centre,
           Eigen::Matrix<double, 6, 1>* direction) {
  const Eigen::Matrix<double, 5, 1> mid = 0.5 * (cell->lo + cell->hi);
  const Eigen::Matrix<double, 6, 1> c = CubePoint(*cell, mid).normalized();
  double cos_rho = 1.0;
  for (int corner = 0; corner < 32; ++corner) {
    Eigen::Matrix<double, 5, 1> y;
    for (int k = 0; k < 5; ++k) y(k) = (corner >> k) & 1 ? cell->hi(k) : cell->lo(k);
    cos_rho = std::min(cos_rho, CubePoint(*cell, y).normalized().dot(c));
  }
  const double sin_rho = std::sqrt(std::max(0.0, 1.0 - cos_rho * cos_rho));
  double h = 0.0, lower = 0.0;
  for (const SupportSet& s : sets) {
    double best = -kInf, best_lower = -kInf;
    for (Eigen::Index j = 0; j < s.v.cols(); ++j) {
      const double dot = c.dot(s.v.col(j));
      best = std::max(best, dot);
      const double r = s.norms(j);
      if (r == 0.0) {
        best_lower = std::max(best_lower, 0.0);
        continue;
      }
      const double cos_t = std::clamp(dot / r, -1.0, 1.0);
      // cos(t + rho), or -1 once t + rho passes pi (cos t < -cos rho).
      const double bound =
          cos_t < -cos_rho
              ? -r
              : r * (cos_t * cos_rho - std::sqrt(std::max(0.0, 1.0 - cos_t * cos_t)) * sin_rho);
      best_lower = std::max(best_lower, bound);
    }
    h += best;
    lower += best_lower;
  }
  cell->lower = lower;
  *at_centre = h;
  *direction = c;
}

double Support(const std::vector<SupportSet>& sets, const Eigen::Matrix<double, 6, 1>& u) {
  double h = 0.0;
  for (const SupportSet& s : sets) h += (u.transpose() * s.v).maxCoeff();
  return h;
}

/// Pattern search for a local minimum of h on the unit sphere from u (seeded rotations of
/// the tangent directions, so a kink of h does not stall it along fixed axes).
void LocalDescent(const std::vector<SupportSet>& sets, Eigen::Matrix<double, 6, 1>* u, double* h,
                  double step, std::mt19937* rng) {
  std::normal_distribution<double> normal;
  while (step > 1e-10) {
    Eigen::Matrix<double, 6, 6> random;
    for (int i = 0; i < 36; ++i) random(i) = normal(*rng);
    random.col(0) = *u;
    const Eigen::Matrix<double, 6, 6> Q = random.householderQr().householderQ();
    bool improved = false;
    for (int k = 1; k < 6 && !improved; ++k) {
      for (double sign : {-1.0, 1.0}) {
        const Eigen::Matrix<double, 6, 1> trial = (*u + sign * step * Q.col(k)).normalized();
        const double ht = Support(sets, trial);
        if (ht < *h) {
          *u = trial;
          *h = ht;
          improved = true;
          break;
        }
      }
    }
    if (!improved) step *= 0.5;
  }
}

/// Brackets min over unit u of h(u) = sum_i max_j u . v_ij, the distance from the origin to
/// the boundary of sum_i conv(sets[i]) when the origin is inside. *upper is h at a direction
/// found (pattern search from the best cells of a branch and bound on the cube-sphere), so the
/// grasp cannot resist that wrench direction beyond it; *lower is the branch and bound's
/// certified bound below every direction, raised to known_lower when that is larger. Stops
/// when upper - lower <= rel_tol * upper, or after max_cells cells.
void SupportEpsilon(const std::vector<Eigen::MatrixXd>& vertex_sets, double known_lower,
                    double rel_tol, int max_cells, double* lower, double* upper, int* cells) {
  std::vector<SupportSet> sets;
  for (const Eigen::MatrixXd& v : vertex_sets) sets.push_back({v, v.colwise().norm().transpose()});
  std::priority_queue<Cell, std::vector<Cell>, std::greater<Cell>> queue;
  double best = kInf;
  Eigen::Matrix<double, 6, 1> best_dir = Eigen::Matrix<double, 6, 1>::UnitX();
  Eigen::Matrix<double, 6, 1> dir;
  int evaluated = 0;
  std::vector<double> start_h;
  std::vector<Eigen::Matrix<double, 6, 1>> start_dir;
  auto push = [&](Cell cell) {
    double h = 0.0;
    Bound(sets, &cell, &h, &dir);
    ++evaluated;
    if (h < best) {
      best = h;
      best_dir = dir;
    }
    if (start_h.size() < 384) {
      start_h.push_back(h);
      start_dir.push_back(dir);
    }
    queue.push(cell);
  };
  // Start: each of the 12 faces split in 2 along every coordinate (384 cells).
  for (int axis = 0; axis < 6; ++axis) {
    for (double sign : {-1.0, 1.0}) {
      for (int part = 0; part < 32; ++part) {
        Cell cell;
        cell.axis = axis;
        cell.sign = sign;
        for (int k = 0; k < 5; ++k) {
          cell.lo(k) = (part >> k) & 1 ? 0.0 : -1.0;
          cell.hi(k) = cell.lo(k) + 1.0;
        }
        push(cell);
      }
    }
  }
  // Pattern search from the centres of the kStarts best starting cells.
  constexpr int kStarts = 16;
  std::vector<std::pair<double, Eigen::Matrix<double, 6, 1>>> starts(start_h.size());
  for (size_t i = 0; i < start_h.size(); ++i) starts[i] = {start_h[i], start_dir[i]};
  std::partial_sort(starts.begin(), starts.begin() + kStarts, starts.end(),
                    [](const auto& a, const auto& b) { return a.first < b.first; });
  std::mt19937 rng(20);
  for (int i = 0; i < kStarts; ++i) {
    Eigen::Matrix<double, 6, 1> u = starts[i].second;
    double h = starts[i].first;
    LocalDescent(sets, &u, &h, 0.2, &rng);
    if (h < best) {
      best = h;
      best_dir = u;
    }
  }
  double bound = queue.top().lower;
  int since_descent = 0;
  while (!queue.empty()) {
    const Cell top = queue.top();
    bound = std::max(top.lower, known_lower);
    if (best - bound <= rel_tol * best || evaluated >= max_cells) break;
    queue.pop();
    int split = 0;
    (top.hi - top.lo).maxCoeff(&split);
    const double middle = 0.5 * (top.lo(split) + top.hi(split));
    Cell a = top, b = top;
    a.hi(split) = middle;
    b.lo(split) = middle;
    const double before = best;
    push(a);
    push(b);
    if (best < before && ++since_descent >= 64) {
      since_descent = 0;
      LocalDescent(sets, &best_dir, &best, 0.02, &rng);
    }
  }
  LocalDescent(sets, &best_dir, &best, 0.02, &rng);
  *lower = std::max(known_lower, std::min(bound, best));
  *upper = best;
  *cells = evaluated;
}

/// Epsilon of sum_i conv(sets[i]) (each set holds the origin), given the epsilon of
/// conv(union_i sets[i]), a subset of the sum and so a lower bound: -1 without force closure;
/// otherwise the support bound's upper end in *epsilon and lower end in *lower, or with
/// options.exact_sums the hull of the Minkowski sum (both ends equal).
bool SumEpsilon(const std::vector<Eigen::MatrixXd>& sets, double union_epsilon,
                const QualityOptions& options, double* epsilon, double* lower, int* cells,
                std::string* why) {
  *cells = 0;
  if (!(union_epsilon > 0)) {
    *epsilon = *lower = -1.0;
    return true;
  }
  if (options.exact_sums) {
    Eigen::MatrixXd sum;
    if (!MinkowskiSumVertices(sets, options.max_hull_points, &sum, why) ||
        !Epsilon(sum, epsilon, nullptr, why)) {
      *epsilon = *lower = kNaN;
      return false;
    }
    *lower = *epsilon;
    return true;
  }
  SupportEpsilon(sets, union_epsilon, options.support_rel_tol, options.max_support_cells, lower,
                 epsilon, cells);
  return true;
}

/// Contact i's local force coordinates x = (f_n[, f_t1, f_t2][, m_n]): the tangential pair
/// only when mu > 0, the moment only for a soft finger. Force = F x, wrench = W x.
struct ContactFrame {
  Eigen::MatrixXd F;       // 3 x dim: the force part of x in W
  Eigen::MatrixXd M;       // 3 x dim: the moment part of x (about p_WRef) in W
  Eigen::MatrixXd T;       // joints x dim: joint torques of x
  Eigen::MatrixXd cone_A;  // rows of the linearised cone, cone_A x <= 0
  int dim = 1;
};

ContactFrame MakeFrame(const GraspProblem& problem, const Contact& c, int edges, double gamma) {
  Eigen::Vector3d t1, t2;
  internal::TangentBasis(c.nhat_W, &t1, &t2);
  const bool tangential = problem.mu > 0;
  const bool moment = gamma > 0;
  ContactFrame fr;
  fr.dim = 1 + (tangential ? 2 : 0) + (moment ? 1 : 0);
  fr.F = Eigen::MatrixXd::Zero(3, fr.dim);
  fr.M = Eigen::MatrixXd::Zero(3, fr.dim);
  const Eigen::Vector3d r = c.p_WC - problem.p_WRef;
  fr.F.col(0) = c.nhat_W;
  if (tangential) {
    fr.F.col(1) = t1;
    fr.F.col(2) = t2;
  }
  for (int k = 0; k < fr.dim; ++k) fr.M.col(k) = r.cross(Eigen::Vector3d(fr.F.col(k)));
  if (moment) fr.M.col(fr.dim - 1) = c.nhat_W;
  fr.T = c.J_WC.transpose() * fr.F;
  if (moment) fr.T.col(fr.dim - 1) = c.soft->Jr_W.transpose() * c.nhat_W;
  const int rows = (tangential ? edges : 0) + (moment ? 2 : 0);
  fr.cone_A = Eigen::MatrixXd::Zero(rows, fr.dim);
  int row = 0;
  if (tangential) {
    // Polygon with vertices mu (cos theta_j, sin theta_j), theta_j = 2 pi j / k: the side
    // between vertices j and j+1 has outward normal at theta_j + pi / k, distance mu cos(pi/k).
    for (int j = 0; j < edges; ++j) {
      const double phi = 2 * kPi * j / edges + kPi / edges;
      fr.cone_A(row, 0) = -problem.mu * std::cos(kPi / edges);
      fr.cone_A(row, 1) = std::cos(phi);
      fr.cone_A(row, 2) = std::sin(phi);
      ++row;
    }
  }
  if (moment) {
    fr.cone_A(row, 0) = -gamma;
    fr.cone_A(row++, fr.dim - 1) = 1;
    fr.cone_A(row, 0) = -gamma;
    fr.cone_A(row++, fr.dim - 1) = -1;
  }
  return fr;
}

/// Vertices, in scaled wrench coordinates [f; moment / L], of contact i's torque-limited
/// set {x in cone : |T x| <= tau_max}.
bool TorqueLimitedVertices(const ContactFrame& fr, const Contact& c, double L,
                           Eigen::MatrixXd* wrenches, std::string* why) {
  const double t_scale = std::max(fr.T.cwiseAbs().maxCoeff(), 1e-300);
  std::vector<int> active;
  for (int j = 0; j < fr.T.rows(); ++j)
    if (fr.T.row(j).norm() > 1e-12 * t_scale) active.push_back(j);
  Eigen::MatrixXd x_vertices;
  if (fr.dim == 1) {
    // f_n in [0, min_j tau_max_j / |T_j|].
    double f_max = kInf;
    for (int j : active) f_max = std::min(f_max, c.tau_max(j) / std::abs(fr.T(j, 0)));
    if (!std::isfinite(f_max)) {
      *why = "unbounded";
      return false;
    }
    x_vertices.resize(1, 2);
    x_vertices << 0.0, f_max;
  } else {
    const int m = static_cast<int>(fr.cone_A.rows() + 2 * active.size());
    Eigen::MatrixXd A(m, fr.dim);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(m);
    A.topRows(fr.cone_A.rows()) = fr.cone_A;
    Eigen::Index row = fr.cone_A.rows();
    // A point strictly inside: a pure normal force at half the smallest torque limit.
    double f0 = kInf;
    for (int j : active) {
      A.row(row) = fr.T.row(j);
      b(row++) = c.tau_max(j);
      A.row(row) = -fr.T.row(j);
      b(row++) = c.tau_max(j);
      if (std::abs(fr.T(j, 0)) > 0) f0 = std::min(f0, 0.5 * c.tau_max(j) / std::abs(fr.T(j, 0)));
    }
    if (!std::isfinite(f0)) f0 = 1.0;
    Eigen::VectorXd x0 = Eigen::VectorXd::Zero(fr.dim);
    x0(0) = f0;
    if (!HalfspaceVertices(A, b, x0, &x_vertices, why)) return false;
  }
  wrenches->resize(6, x_vertices.cols());
  wrenches->topRows(3) = fr.F * x_vertices;
  wrenches->bottomRows(3) = fr.M * x_vertices / L;
  return true;
}

}  // namespace

namespace internal {
void TangentBasis(const Eigen::Vector3d& n, Eigen::Vector3d* t1, Eigen::Vector3d* t2) {
  Eigen::Vector3d a = Eigen::Vector3d::UnitZ().cross(n);
  if (a.norm() < 0.1) a = Eigen::Vector3d::UnitX().cross(n);
  *t1 = a.normalized();
  *t2 = n.cross(*t1);
}
}  // namespace internal

const char* ToString(LengthSource s) {
  switch (s) {
    case LengthSource::kOption:
      return "option";
    case LengthSource::kObjectRadius:
      return "object_radius";
    case LengthSource::kContactRadius:
      return "contact_radius";
  }
  return "?";
}

const char* ToString(QualityStatus s) { return s == QualityStatus::kOk ? "ok" : "numerical_error"; }

bool QualityOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (friction_edges < 3)
    return fail("friction_edges: must be >= 3, got " + std::to_string(friction_edges));
  if (max_hull_points < 1) return fail("max_hull_points: must be >= 1");
  if (!(support_rel_tol > 0 && support_rel_tol < 1))
    return fail("support_rel_tol: must be in (0, 1)");
  if (max_support_cells < 1000) return fail("max_support_cells: must be >= 1000");
  if (characteristic_length_m &&
      !(std::isfinite(*characteristic_length_m) && *characteristic_length_m > 0))
    return fail("characteristic_length_m: must be finite and > 0");
  if (object_radius_m && !(std::isfinite(*object_radius_m) && *object_radius_m > 0))
    return fail("object_radius_m: must be finite and > 0");
  return true;
}

std::string GraspQuality::BriefReport() const {
  std::ostringstream out;
  out << "quality " << ToString(status) << ": force_closure " << (force_closure ? "yes" : "no")
      << ", epsilon_l1 " << epsilon_l1 << ", epsilon_linf " << epsilon_linf << ", volume_l1 "
      << volume_l1 << ", epsilon_torque_limited " << epsilon_torque_limited << " N (L "
      << characteristic_length_m << " m, " << ToString(length_source) << ", " << friction_edges
      << " edges)";
  if (!message.empty()) out << "; " << message;
  return out.str();
}

GraspQuality ComputeGraspQuality(const GraspProblem& problem, const QualityOptions& options) {
  std::string why;
  if (!problem.IsValid(&why)) throw std::invalid_argument(why);
  if (!options.IsValid(&why)) throw std::invalid_argument("QualityOptions." + why);

  GraspQuality q;
  q.status = QualityStatus::kOk;
  q.friction_edges = options.friction_edges;
  if (options.characteristic_length_m) {
    q.characteristic_length_m = *options.characteristic_length_m;
    q.length_source = LengthSource::kOption;
  } else if (options.object_radius_m) {
    q.characteristic_length_m = *options.object_radius_m;
    q.length_source = LengthSource::kObjectRadius;
  } else {
    double r = 0.0;
    for (const Contact& c : problem.contacts) r = std::max(r, (c.p_WC - problem.p_WRef).norm());
    if (!(r > 0))
      throw std::invalid_argument(
          "characteristic_length: every contact is at the reference point; set "
          "QualityOptions.characteristic_length_m or object_radius_m");
    q.characteristic_length_m = r;
    q.length_source = LengthSource::kContactRadius;
  }
  const double L = q.characteristic_length_m;
  const int k = options.friction_edges;

  // Primitive wrenches of each contact, unit normal force.
  std::vector<Eigen::MatrixXd> primitives;
  std::vector<ContactFrame> frames;
  int total = 0;
  for (const Contact& c : problem.contacts) {
    const double gamma =
        options.soft_finger_moment && c.soft && c.soft->gamma_m > 0 ? c.soft->gamma_m : 0.0;
    if (gamma > 0) ++q.soft_contacts;
    frames.push_back(MakeFrame(problem, c, k, gamma));
    const ContactFrame& fr = frames.back();
    const int signs = gamma > 0 ? 2 : 1;
    Eigen::MatrixXd w(6, k * signs);
    for (int j = 0; j < k; ++j) {
      const double theta = 2 * kPi * j / k;
      Eigen::VectorXd x = Eigen::VectorXd::Zero(fr.dim);
      x(0) = 1.0;
      if (problem.mu > 0) {
        x(1) = problem.mu * std::cos(theta);
        x(2) = problem.mu * std::sin(theta);
      }
      for (int s = 0; s < signs; ++s) {
        if (gamma > 0) x(fr.dim - 1) = s == 0 ? gamma : -gamma;
        w.col(j * signs + s) << fr.F * x, fr.M * x / L;
      }
    }
    total += static_cast<int>(w.cols());
    primitives.push_back(std::move(w));
  }

  std::vector<std::string> notes;
  // L1: the hull of the union.
  Eigen::MatrixXd all(6, total);
  int col = 0;
  for (const Eigen::MatrixXd& w : primitives) {
    all.middleCols(col, w.cols()) = w;
    col += static_cast<int>(w.cols());
  }
  double volume = 0.0;
  if (Epsilon(all, &q.epsilon_l1, &volume, &why)) {
    q.volume_l1 = volume;
    q.force_closure = q.epsilon_l1 > 0;
  } else {
    q.status = QualityStatus::kNumericalError;
    q.epsilon_l1 = kNaN;
    notes.push_back("epsilon_l1: " + why);
  }

  // L-infinity: the Minkowski sum of each contact's conv({0} u edges). It contains W_L1, so
  // it holds the origin strictly inside exactly when W_L1 does.
  if (options.compute_linf) {
    std::vector<Eigen::MatrixXd> sets;
    for (const Eigen::MatrixXd& w : primitives) {
      Eigen::MatrixXd s(6, w.cols() + 1);
      s << Eigen::VectorXd::Zero(6), w;
      sets.push_back(std::move(s));
    }
    if (std::isnan(q.epsilon_l1)) {
      q.epsilon_linf = kNaN;
    } else if (!SumEpsilon(sets, q.epsilon_l1, options, &q.epsilon_linf, &q.epsilon_linf_lower,
                           &q.support_cells, &why)) {
      q.status = QualityStatus::kNumericalError;
      notes.push_back("epsilon_linf: " + why);
    }
  }

  // Torque-limited: the Minkowski sum of each contact's polytope of feasible wrenches.
  if (options.compute_torque_limited) {
    std::vector<Eigen::MatrixXd> sets;
    bool ok = true;
    for (int i = 0; i < problem.num_contacts() && ok; ++i) {
      Eigen::MatrixXd v;
      if (!TorqueLimitedVertices(frames[i], problem.contacts[i], L, &v, &why)) {
        ok = false;
        why = "contacts[" + std::to_string(i) + "]: " +
              (why == "unbounded" ? "unbounded torque-limited force set (a force in the cone "
                                    "needs no joint torque)"
                                  : why);
        notes.push_back("epsilon_torque_limited: " + why);
      }
      sets.push_back(std::move(v));
    }
    if (ok) {
      // The origin is strictly inside the sum exactly when the vertices' union positively
      // spans R^6, i.e. when it is strictly inside their (small) union's hull.
      Eigen::Index count = 0;
      for (const Eigen::MatrixXd& v : sets) count += v.cols();
      Eigen::MatrixXd union_points(6, count);
      count = 0;
      for (const Eigen::MatrixXd& v : sets) {
        union_points.middleCols(count, v.cols()) = v;
        count += v.cols();
      }
      double union_epsilon = -1.0;
      int cells = 0;
      if (!Epsilon(union_points, &union_epsilon, nullptr, &why) ||
          !SumEpsilon(sets, union_epsilon, options, &q.epsilon_torque_limited,
                      &q.epsilon_torque_limited_lower, &cells, &why)) {
        q.status = QualityStatus::kNumericalError;
        q.epsilon_torque_limited = kNaN;
        notes.push_back("epsilon_torque_limited: " + why);
      }
      q.support_cells += cells;
      q.torque_limited_force_closure = q.epsilon_torque_limited > 0;
    }
  }
  for (size_t i = 0; i < notes.size(); ++i) q.message += (i ? "; " : "") + notes[i];
  return q;
}

}  // namespace bigrasp::gfo
