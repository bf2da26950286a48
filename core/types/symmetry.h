#pragma once
// Symmetries of an object model, as BOP's models_info.json stores them: discrete ones as rigid
// transforms of the model frame onto itself, continuous ones as an axis through a point. Object
// frame, metres.
#include <Eigen/Geometry>
#include <vector>

namespace vklabel {

struct ContinuousSymmetry {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // any length; normalised where used
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // a point on the axis
};

struct ObjectSymmetries {
  std::vector<Eigen::Isometry3d> discrete;  // T_object_object, identity not included
  std::vector<ContinuousSymmetry> continuous;
  bool empty() const { return discrete.empty() && continuous.empty(); }
};

}  // namespace vklabel
