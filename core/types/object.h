#pragma once
// Objects of a scene: which mesh, which labels, where (T_world_object).
#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "core/types/symmetry.h"

namespace vklabel {

// Kind of symmetry of an object class (the library's `symmetry` key), for evaluation and for the
// aligner's pose search; ObjectClass::symmetries holds the transforms.
enum class Symmetry { None, Discrete, Continuous };

// One entry of the object library (LabelFusion object_data.yaml plus our fields).
struct ObjectClass {
  std::string name;        // library key, e.g. "003_cracker_box"
  std::string mesh_path;   // absolute, resolved relative to the library file
  // Mesh file units to metres ('scale' key, e.g. 0.001 for millimetres), applied on load; none =
  // the file is metres, and a mesh too large for that is refused (mesh::loadObjectMesh).
  std::optional<double> scale;
  int label = 0;           // class id written to label images (1..65535; 0 = background)
  std::string class_name;  // human-readable class, defaults to name
  Symmetry symmetry = Symmetry::None;
  // The library's symmetry data (docs/meshes.md): a continuous one about symmetry_axis (default
  // z), discrete ones from symmetry_transforms. `symmetry: discrete` with no transforms is
  // allowed (older libraries) and then lists none.
  ObjectSymmetries symmetries;
  // No symmetry_offset given: the continuous axis passes through the centre of the mesh's
  // bounding box, known once the mesh is loaded (mesh::objectSymmetries).
  bool symmetry_offset_at_bounds_centre = false;
};

// Quality of an alignment, stored with the object (alignment stage).
struct FitStats {
  double rmse_m = 0.0;
  double inlier_fraction = 0.0;
  double overlap = 0.0;
  bool passed = false;
  std::string method;  // "3-point", "1-click", "ground truth", ...
};

// One placed object in a scene: the one record the scene file, the aligner, synth, the label job,
// the exporters and the GUI share. In a scene's list, its position is the render order
// (== LabelFrame::objects order, == BOP gt_id).
struct ObjectInstance {
  std::string object;  // ObjectClass::name
  int class_id = 0;    // == ObjectClass::label
  int instance_id = 0; // unique in the scene, 1..65535
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  std::string mesh_path;  // absolute after loading (objects.yaml stores it relative to the scene folder)
  std::optional<FitStats> fit;  // how it was aligned; none for objects placed without a fit
};

}  // namespace vklabel
