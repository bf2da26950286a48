#pragma once
// Objects of a scene: which mesh, which labels, where (T_world_object).
#include <Eigen/Geometry>
#include <string>

namespace vklabel {

// Symmetry of an object class, for evaluation and for the aligner's pose search.
enum class Symmetry { None, Discrete, Continuous };

// One entry of the object library (LabelFusion object_data.yaml plus our fields).
struct ObjectClass {
  std::string name;        // library key, e.g. "003_cracker_box"
  std::string mesh_path;   // absolute, resolved relative to the library file
  int label = 0;           // class id written to label images (1..65535; 0 = background)
  std::string class_name;  // human-readable class, defaults to name
  Symmetry symmetry = Symmetry::None;
};

// One placed object in a scene.
struct ObjectInstance {
  std::string object;  // ObjectClass::name
  int class_id = 0;    // == ObjectClass::label
  int instance_id = 0; // unique in the scene, 1..65535
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
};

}  // namespace vklabel
