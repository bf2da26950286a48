#include "gui/orbit_camera.h"

#include <algorithm>

namespace vklabel::gui {

void OrbitCamera::orbit(double yaw_rad, double pitch_rad) {
  const Eigen::Vector3d pivot = T_world_camera * Eigen::Vector3d(0, 0, pivot_m);
  const Eigen::Vector3d right = T_world_camera.linear().col(0);
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(yaw_rad, up) * Eigen::AngleAxisd(pitch_rad, right)).toRotationMatrix();
  T_world_camera.linear() = R * T_world_camera.linear();
  T_world_camera.translation() = pivot + R * (T_world_camera.translation() - pivot);
}

void OrbitCamera::pan(double right_m, double down_m) {
  T_world_camera.translation() += T_world_camera.linear() * Eigen::Vector3d(right_m, down_m, 0);
}

void OrbitCamera::zoom(double factor) {
  const Eigen::Vector3d pivot = T_world_camera * Eigen::Vector3d(0, 0, pivot_m);
  pivot_m = std::clamp(pivot_m * factor, 0.02, 50.0);
  T_world_camera.translation() = pivot - T_world_camera.linear().col(2) * pivot_m;
}

Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& at, const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (at - eye).normalized();
  Eigen::Vector3d x = z.cross(-up);
  if (x.norm() < 1e-6) x = z.unitOrthogonal();
  x.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << x, z.cross(x), z;
  T.translation() = eye;
  return T;
}

OrbitCamera meshViewCamera(const align::ModelCloud& model) {
  OrbitCamera c;
  c.up = Eigen::Vector3d::UnitZ();
  // 50 degrees vertical field of view: 2.6 radii frame the model with a margin.
  c.pivot_m = std::max(0.05, 2.6 * model.radius);
  const Eigen::Vector3d dir = Eigen::Vector3d(0.8, -1.0, 0.7).normalized();
  c.T_world_camera = lookAt(model.centroid + dir * c.pivot_m, model.centroid, c.up);
  return c;
}

}  // namespace vklabel::gui
