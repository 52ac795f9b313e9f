// Links against the installed bigrasp and checks one real computation.
#include <bigrasp/gfo/grasp_problem.h>

#include <cstdio>

int main() {
  bigrasp::gfo::GraspProblem problem;
  bigrasp::gfo::Contact c;
  c.hand = "right";
  c.p_WC = {0.1, 0, 0};
  c.nhat_W = {-1, 0, 0};
  c.J_WC = Eigen::Matrix3Xd::Identity(3, 3);
  c.tau_max = Eigen::Vector3d::Constant(0.7);
  problem.contacts.push_back(c);
  std::string why;
  if (!problem.IsValid(&why)) {
    std::fprintf(stderr, "consumer: %s\n", why.c_str());
    return 1;
  }
  // Moment arm of a unit y-force at x = 0.1 m about the origin is 0.1 N m about z.
  const double m_z = problem.GraspMatrix()(5, 1);
  std::printf("consumer: G(5,1) = %g\n", m_z);
  return m_z == 0.1 ? 0 : 1;
}
