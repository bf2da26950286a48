#include "core/eval/umeyama.h"

#include <Eigen/SVD>

#include "core/types/error.h"

namespace vklabel::eval {

Eigen::Isometry3d Similarity::apply(const Eigen::Isometry3d& T) const {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = R * T.rotation();
  out.translation() = apply(Eigen::Vector3d(T.translation()));
  return out;
}

Similarity alignUmeyama(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& y,
                        bool with_scale) {
  VKL_CHECK(x.size() == y.size()) << "alignment: " << x.size() << " source points but " << y.size()
                                  << " target points";
  VKL_CHECK(x.size() >= 3) << "alignment: needs at least 3 point pairs, got " << x.size();
  const double n = double(x.size());

  Eigen::Vector3d mx = Eigen::Vector3d::Zero(), my = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;

  // Cross-covariance Sigma = 1/n sum (y - my)(x - mx)^T and the variance of x (Umeyama eq. 36-38).
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  double var_x = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    const Eigen::Vector3d dx = x[i] - mx;
    sigma += (y[i] - my) * dx.transpose();
    var_x += dx.squaredNorm();
  }
  sigma /= n;
  var_x /= n;

  Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  // S flips the axis of the smallest singular value when U V^T would be a reflection, giving the
  // best proper rotation (Umeyama eq. 39-40).
  Eigen::Vector3d s(1.0, 1.0, 1.0);
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) s(2) = -1.0;

  Similarity a;
  a.R = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  if (with_scale) {
    VKL_CHECK(var_x > 0.0) << "alignment: cannot estimate a scale, all source points coincide";
    a.scale = svd.singularValues().dot(s) / var_x;
  }
  a.t = my - a.scale * (a.R * mx);
  return a;
}

}  // namespace vklabel::eval
