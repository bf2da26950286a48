#include "core/fusion/refine_poses.h"

#include <vector>

#include "core/fusion/detail/pipeline_desc.h"
#include "core/fusion/surfel_codec.h"
#include "core/types/error.h"

namespace vklabel::fusion {

namespace {

uint32_t mapCapacity(const SurfelMap& map) {
  VKL_CHECK(!map.surfels.empty()) << "pose refinement: the map has no surfels";
  VKL_CHECK(map.surfels.size() <= FusionConfig::kMaxCapacity)
      << "pose refinement: a map of " << map.surfels.size() << " surfels, over the " << FusionConfig::kMaxCapacity
      << " a prediction addresses";
  return uint32_t(map.surfels.size());
}

}  // namespace

FusionConfig PoseRefiner::trackingConfig(FusionConfig config, const RefineOptions& options) {
  config.icp_iterations = options.icp_iterations;
  return config;
}

PoseRefiner::PoseRefiner(const gpu::Context& ctx, const FusionConfig& config, const Intrinsics& K,
                         const SurfelMap& map, const RefineOptions& options)
    : ctx_(ctx),
      config_(trackingConfig(config, options)),
      K_(K),
      surfels_(ctx, mapCapacity(map)),
      preprocessor_(ctx, config_),
      predictor_(ctx, config_, K),
      tracker_(ctx, config_),
      frame_(ctx, K),
      prediction_(ctx, K) {
  for (int it : options.icp_iterations)
    VKL_CHECK(it >= 0) << "pose refinement: a negative number of iterations (" << it << ")";
  std::vector<layout::Surfel> packed;
  packed.reserve(map.surfels.size());
  for (const SurfelPoint& s : map.surfels) {
    SurfelValues v;
    v.position = s.position;
    v.normal = s.normal;
    v.confidence = s.confidence;
    v.radius = s.radius;
    v.color = uint32_t(s.color[0]) | uint32_t(s.color[1]) << 8 | uint32_t(s.color[2]) << 16;
    v.init_time = s.init_time;
    v.last_seen = s.last_seen;
    packed.push_back(encodeSurfel(v));
  }
  surfels_.buffers[surfels_.current].uploadBytes(packed.data(), packed.size() * sizeof(layout::Surfel));
  surfels_.count = uint32_t(packed.size());
}

PoseRefinement PoseRefiner::run(const Frame& frame, const Eigen::Isometry3d& T_fused) const {
  VKL_CHECK(frame.depth.width == K_.width && frame.depth.height == K_.height)
      << "pose refinement: frame " << frame.index << " is " << frame.depth.width << "x" << frame.depth.height
      << ", the refiner was set up for " << K_.width << "x" << K_.height << " (the fused resolution)";
  // Preprocessing, the prediction and tracking in one submission: nothing between them needs the CPU.
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    preprocessor_.record(cmd, frame, frame_);
    ctx_.markStage(cmd, ModelPredictor::profileLabel(ModelPredictor::Maps::All));
    predictor_.record(cmd, surfels_, T_fused, 0, config_.prediction_min_confidence, prediction_,
                      ModelPredictor::Filter::All);
    gpu::computeBarrier(cmd);
    ctx_.markStage(cmd, "track");
    tracker_.record(cmd, frame_, prediction_, T_fused);
  }, "refine");
  preprocessor_.finish(frame_);
  const TrackingResult tr = tracker_.result(frame_, T_fused);
  PoseRefinement out;
  out.refined = !tr.lost;
  out.kept_reason = tr.lost ? tr.lost_reason : "";
  out.T_world_camera = tr.T_world_camera;  // the fused pose when lost
  out.rmse_m = tr.rmse_m;
  out.inlier_fraction = tr.inlier_fraction;
  const Eigen::Isometry3d d = T_fused.inverse() * out.T_world_camera;
  out.correction_m = d.translation().norm();
  out.correction_deg = Eigen::AngleAxisd(d.linear()).angle() / kDegToRad;
  return out;
}

}  // namespace vklabel::fusion
