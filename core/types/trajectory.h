#pragma once
// A camera trajectory: timestamped poses T_world_camera (x_world = T_world_camera * x_camera).
#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

namespace vklabel {

struct StampedPose {
  double timestamp = 0.0;  // seconds
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
};

struct Trajectory {
  std::vector<StampedPose> poses;  // in file order; timestamps need not be uniform
  bool empty() const { return poses.empty(); }
  size_t size() const { return poses.size(); }
};

}  // namespace vklabel
