#pragma once
// The cameras of the map view and the mesh side view: a pose that orbits, pans and zooms about a
// pivot point in front of it (camera frame: x right, y down, z forward).
#include <Eigen/Geometry>

#include "core/align/model.h"

namespace vklabel::gui {

struct OrbitCamera {
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  double pivot_m = 1.0;  // distance to the pivot along the viewing direction
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // yaw turns about this world axis

  void orbit(double yaw_rad, double pitch_rad);
  void pan(double right_m, double down_m);
  void zoom(double factor);  // pivot distance x factor
};

// Camera at `eye` looking at `at`, image y pointing along -up as far as possible.
Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& at, const Eigen::Vector3d& up);

// The mesh side view's default camera: looking at the model's centroid from a fixed oblique
// direction, far enough to frame the whole model.
OrbitCamera meshViewCamera(const align::ModelCloud& model);

}  // namespace vklabel::gui
