#pragma once
// Pose refinement against the finished map (`vklabel fuse --refine-poses`): each frame's depth
// and colour tracked once more, at full resolution, against the whole final map predicted at the
// frame's fused pose, without fusing. Fusion tracks a frame against the map as it was then (the
// active part, still growing), so its poses wander about the final surface by millimetres; the
// labels are rendered from the final map's object poses, and a frame re-aligned to that map
// agrees with it. Stages reused: Preprocessor, ModelPredictor (Filter::All), Tracker.
#include <Eigen/Geometry>
#include <array>
#include <string>

#include "core/fusion/fusion_config.h"
#include "core/fusion/maps.h"
#include "core/fusion/predict.h"
#include "core/fusion/preprocess.h"
#include "core/fusion/track.h"
#include "core/gpu/context.h"
#include "core/types/frame.h"
#include "core/types/surfel_map.h"

namespace vklabel::fusion {

struct RefineOptions {
  // Gauss-Newton iterations per pyramid level (0: finest). The start is millimetres from the
  // answer: the coarse levels only guard against a bad start, the finest level (where sub-pixel
  // agreement is won) gets twice tracking's.
  std::array<int, kernels::kPyramidLevels> icp_iterations{20, 3, 2};
};

struct PoseRefinement {
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  // refined, or the fused pose (kept)
  bool refined = false;
  std::string kept_reason;  // the tracking gate that failed (lost_reason) when not refined
  double rmse_m = 0.0, inlier_fraction = 0.0;
  double correction_m = 0.0, correction_deg = 0.0;  // refined against fused, in the camera frame
};

class PoseRefiner {
 public:
  // map: the finished map (world frame, metres), uploaded once. Its surfels of at least
  // config.prediction_min_confidence are predicted whatever their age (the map is done); the
  // tracking gates are config's. Throws vklabel::Error for an empty map or one over
  // FusionConfig::kMaxCapacity surfels.
  PoseRefiner(const gpu::Context& ctx, const FusionConfig& config, const Intrinsics& K, const SurfelMap& map,
              const RefineOptions& options = {});
  // frame (as fused: after downsampling, intrinsics K) at its fused pose -> the refined pose, or
  // the fused one when the refinement fails the tracking gates (Tracker's lost decision).
  PoseRefinement run(const Frame& frame, const Eigen::Isometry3d& T_world_camera_fused) const;

  const Intrinsics& intrinsics() const { return K_; }

 private:
  static FusionConfig trackingConfig(FusionConfig config, const RefineOptions& options);

  const gpu::Context& ctx_;
  FusionConfig config_;  // with the refinement's iterations
  Intrinsics K_;
  SurfelStore surfels_;
  Preprocessor preprocessor_;
  ModelPredictor predictor_;
  Tracker tracker_;
  mutable PreprocessedFrame frame_;
  mutable ModelPrediction prediction_;
};

}  // namespace vklabel::fusion
