#pragma once
// CPU references of the tracker's GPU passes, track_terms.comp and track_solve.comp (the same
// association, weights and Jacobians, in double). They define what the GPU passes compute;
// tests/fusion/tracking_test.cpp compares them with tolerances.
#include <Eigen/Geometry>
#include <vector>

#include "core/fusion/fusion_config.h"
#include "core/kernels/reduction.h"
#include "core/types/intrinsics.h"

namespace vklabel::fusion {

// Host copies of one pyramid level's maps, laid out as on the GPU.
struct TrackingMaps {
  Intrinsics K;
  int level = 0;  // the pyramid level (its rgb_min_gradient)
  std::vector<Eigen::Vector4f> cur_vertex, cur_normal, model_vertex, model_normal;
  std::vector<float> cur_intensity, model_intensity;
};
// track_terms.comp: the joint system at T_world_camera (rgb_weight 0: ICP only).
kernels::NormalEquations trackingSystemReference(const TrackingMaps& maps, const Eigen::Isometry3d& T_world_camera,
                                                 const Eigen::Isometry3d& T_model_world, const FusionConfig& config,
                                                 float rgb_weight);
// track_solve.comp: one Gauss-Newton step T <- exp(x) T; false (T unchanged) without a solution.
bool applyTrackingStep(const kernels::NormalEquations& system, Eigen::Isometry3d& T_world_camera);

}  // namespace vklabel::fusion
