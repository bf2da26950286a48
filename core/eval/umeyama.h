#pragma once
// Closed-form least-squares alignment of two corresponding point sets (Horn 1987 / Umeyama 1991):
// trajectories for ATE (trajectory_metrics.h) and landmark fits for objects (core/align).
#include <vector>

#include <Eigen/Geometry>

namespace vklabel::eval {

// y = scale * R * x + t. scale is 1 for a rigid (SE(3)) alignment.
struct Similarity {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double scale = 1.0;

  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return scale * (R * x) + t; }
  // A camera pose moved into the target frame: rotation R * R_c, position apply(t_c).
  Eigen::Isometry3d apply(const Eigen::Isometry3d& T) const;
};

// The R, t (and scale when with_scale) minimising sum_i |y_i - (scale R x_i + t)|^2, with R a
// proper rotation (det +1, reflections excluded). Needs x.size() == y.size() >= 3; throws
// vklabel::Error otherwise, and when with_scale is set but the x points all coincide.
Similarity alignUmeyama(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& y,
                        bool with_scale = false);

}  // namespace vklabel::eval
