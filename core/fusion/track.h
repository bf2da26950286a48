#pragma once
// Frame-to-model tracking (ElasticFusion's RGBDOdometry): joint point-to-plane ICP and
// photometric Gauss-Newton on the GPU.
#include <Eigen/Geometry>
#include <array>

#include "core/fusion/fusion_config.h"
#include "core/fusion/layout.h"
#include "core/fusion/maps.h"
#include "core/gpu/pipeline.h"
#include "core/kernels/reduction.h"

namespace vklabel::fusion {

struct TrackingResult {
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  bool lost = false;
  const char* lost_reason = "";
  double rmse_m = 0.0;
  uint64_t inliers = 0;       // finest level
  double inlier_fraction = 0.0;
  double condition = 0.0;     // of the finest-level 6x6 system
  uint64_t photometric_terms = 0;  // finest level
  std::array<uint32_t, kernels::kPyramidLevels> steps{};  // Gauss-Newton steps applied per level (0: finest)
  kernels::NormalEquations system;  // the last iteration's (finest level unless it stopped early)
};

class Tracker {
 public:
  Tracker(const gpu::Context& ctx, const FusionConfig& config);
  // Frame-to-model joint ICP + photometric tracking: current frame + model prediction + initial
  // pose -> pose and quality. All iterations run in one GPU submission (the estimate stays on
  // the GPU); the photometric term is used when the frame has colour and rgb_weight > 0.
  TrackingResult run(const PreprocessedFrame& frame, const ModelPrediction& model,
                     const Eigen::Isometry3d& T_world_camera_init) const;
  // run() in two steps, for a caller that records the tracking into a submission with other work
  // (FusionEngine: after preprocessing): record() sets the initial pose in host-visible memory
  // and records every iteration; result() reads the outcome once that submission has completed
  // (frame.valid_pixels set by then). One tracking in flight at a time.
  void record(VkCommandBuffer cmd, const PreprocessedFrame& frame, const ModelPrediction& model,
              const Eigen::Isometry3d& T_world_camera_init) const;
  TrackingResult result(const PreprocessedFrame& frame, const Eigen::Isometry3d& T_world_camera_init) const;

 private:
  const gpu::Context& ctx_;
  FusionConfig config_;
  gpu::ComputePipeline terms_[2], solve_;  // terms_[1]: with the photometric term
  uint32_t groups_;  // kernels::reduceGroups
  gpu::Buffer<float> partials_;
  mutable gpu::Buffer<fusion::layout::TrackState> state_;
  mutable gpu::Buffer<uint32_t> terms_groups_;  // the terms pass's indirect group counts (track_solve.comp)
};

// Whether tracking at pyramid `level` of a width x height image takes its ICP and photometric
// rows on the checkerboard (FusionConfig::icp_checkerboard_min_pixels; finest level only).
bool onCheckerboard(const FusionConfig& config, int level, int width, int height);

}  // namespace vklabel::fusion
