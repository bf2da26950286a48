#pragma once
// The alignment pipeline after a rough pose: crop the scene near the placed model, ICP, re-crop,
// until the pose settles; then the fit quality on the final crop. And the 3-point entry to it.
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "core/align/cloud.h"
#include "core/align/crop.h"
#include "core/align/icp.h"
#include "core/align/landmarks.h"
#include "core/align/model.h"
#include "core/align/quality.h"

namespace vklabel::align {

struct RefineOptions {
  CropOptions crop;
  IcpOptions icp;
  QualityOptions quality;
  // Crop + ICP rounds; later rounds run only the finest ICP level. Stops early once a round moves
  // the pose less than 0.5 mm and 0.25 degrees (the crop then hardly changes).
  int max_rounds = 3;
};

struct PoseFit {
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  FitQuality quality;
  size_t cropped = 0;  // scene points in the final crop
  int rounds = 0;
  int icp_iterations = 0;
};

// Throws when fewer than 6 scene points lie within the crop distance of the rough pose. The
// quality is judged under `visibility` when given (it must frame the result), else under the
// target's visibility framed on the result.
PoseFit refinePose(const AlignTarget& target, const ModelCloud& model, const Eigen::Isometry3d& T_rough,
                   const RefineOptions& options = {}, const SceneVisibility* visibility = nullptr);

// The quality of a pose as refinePose judges its result: the crop round it, then evaluateFit
// (rounds and ICP iterations 0).
PoseFit evaluatePose(const AlignTarget& target, const ModelCloud& model, const Eigen::Isometry3d& T_world_object,
                     const RefineOptions& options = {}, const SceneVisibility* visibility = nullptr);

// Landmark fit (fitLandmarks) then refinePose. *landmark_rms_m receives the landmark residual.
PoseFit alignThreePoint(const AlignTarget& target, const ModelCloud& model,
                        const std::vector<Eigen::Vector3d>& scene_points,
                        const std::vector<Eigen::Vector3d>& model_points, const RefineOptions& options = {},
                        double* landmark_rms_m = nullptr);

}  // namespace vklabel::align
