#include "core/align/rotations.h"

#include <cmath>

namespace vklabel::align {

std::vector<Eigen::Matrix3d> uniformRotations(int n) {
  // Alexa 2022, Algorithm 1: phi = sqrt(2), psi is the real root of psi^4 = psi + 4.
  constexpr double kPi = 3.14159265358979323846;
  const double phi = std::sqrt(2.0), psi = 1.533751168755204288118041;
  std::vector<Eigen::Matrix3d> out;
  out.reserve(size_t(std::max(0, n)));
  for (int i = 0; i < n; ++i) {
    const double s = i + 0.5, t = s / n;
    const double r = std::sqrt(t), R = std::sqrt(1.0 - t);
    const double alpha = 2 * kPi * s / phi, beta = 2 * kPi * s / psi;
    const Eigen::Quaterniond q(R * std::cos(beta), r * std::sin(alpha), r * std::cos(alpha), R * std::sin(beta));
    out.push_back(q.normalized().toRotationMatrix());
  }
  return out;
}

std::vector<Eigen::Matrix3d> axisRotations() {
  std::vector<Eigen::Matrix3d> out;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& p : perms)
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
      for (int k = 0; k < 3; ++k) R(k, p[k]) = (signs >> k) & 1 ? -1.0 : 1.0;
      if (R.determinant() > 0) out.push_back(R);
    }
  return out;
}

}  // namespace vklabel::align
