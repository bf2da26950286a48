#pragma once
// `vklabel eval poses`: the objects of an estimated scene folder against a ground-truth one, frame
// by frame, with BOP's pose errors (core/eval/pose_errors.h) and the library's symmetries.
// Objects are matched by instance id; each pose is taken in the camera of the frame, from each
// scene's own trajectory (T_camera_object = T_world_camera⁻¹ · T_world_object), so an estimate
// in another world frame (a fused scene) is compared where it matters, in the images.
#include <optional>
#include <string>
#include <vector>

#include "core/eval/pose_errors.h"
#include "core/gpu/context.h"

namespace vklabel::eval {

struct ScenePoseOptions {
  std::string gt_scene, est_scene;  // scene folders (docs/scene.md)
  int first_frame = 0;              // frames [first_frame, end_frame) of the ground truth's log
  int end_frame = -1;               // -1 = to the end
  VsdOptions vsd;                   // delta and taus; the diameter is set per object
  double max_sym_disc_step = 0.01;  // BOP's continuous symmetry sampling
};

// The errors of one object in one frame. VSD and MSPD only where the object is in view (its
// model rendered at the true pose covers a pixel); the others in every frame.
struct FramePoseErrors {
  int frame = 0;  // log frame index
  bool in_view = false;
  double add = 0, add_s = 0, mssd = 0;  // metres
  double re_deg = 0, te = 0;            // degrees, metres
  std::optional<double> mspd;           // pixels
  std::vector<double> vsd;              // one per tau; empty when not in view
};

struct ErrorSummary {
  size_t count = 0;
  double mean = 0, max = 0;
};

struct ObjectPoseErrors {
  int instance_id = 0;
  std::string object;  // library name
  double diameter = 0;  // metres (the model's largest vertex distance)
  size_t symmetry_transforms = 1;  // the identity included
  std::vector<FramePoseErrors> frames;
  ErrorSummary add, add_s, mssd, mspd, re_deg, te;
  ErrorSummary vsd;  // over frames in view and taus
};

struct ScenePoseEvaluation {
  std::vector<ObjectPoseErrors> objects;  // ground-truth order
  std::vector<std::string> missing;  // ground-truth objects without an estimate ("name (instance N)")
  std::vector<std::string> extra;    // estimated objects not in the ground truth
  std::vector<std::string> warnings;
  int first_frame = 0, end_frame = 0;
  std::vector<double> taus;
};

// Throws vklabel::Error naming the file, frame or object on bad input (no pose for a frame, an
// instance id that names different objects in the two scenes, no objects in common).
ScenePoseEvaluation evaluateScenePoses(const gpu::Context& ctx, const ScenePoseOptions& options);

}  // namespace vklabel::eval
