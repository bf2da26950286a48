#include "core/fusion/track.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstring>

#include "core/fusion/layout.h"
#include "core/fusion/detail/pipeline_desc.h"
#include "core/fusion/shaders.h"

namespace vklabel::fusion {

namespace L = fusion::layout;

namespace {

using K = gpu::BindingKind;

// track_terms.comp with or without the photometric term (a specialization constant: on lavapipe
// a branch on a push constant costs as much as the work it skips).
gpu::ComputePipeline termsPipeline(const gpu::Context& ctx, const FusionConfig& c, bool photometric) {
  gpu::ComputePipelineDesc d;
  d.shader = shaders::track_terms_comp;
  d.bindings = {K::TexelVec4,     K::TexelVec4,     K::TexelVec4, K::TexelVec4,    K::TexelVec4,
                K::TexelFloat,    K::StorageBuffer, K::StorageBuffer, K::TexelUint, K::StorageBuffer};
  d.push_constant_bytes = sizeof(L::TrackParams);
  d.spec_constants = {{VKL_SPEC_VARIANT, photometric ? 1u : 0u}, gpu::SpecConstant::f(3, c.icp_sigma_a),
                      gpu::SpecConstant::f(4, c.icp_sigma_b), gpu::SpecConstant::f(5, c.icp_huber_k)};
  return gpu::ComputePipeline(ctx, d);
}

}  // namespace

bool onCheckerboard(const FusionConfig& config, int level, int width, int height) {
  return level == 0 && width * height >= config.icp_checkerboard_min_pixels;
}

Tracker::Tracker(const gpu::Context& ctx, const FusionConfig& c)
    : ctx_(ctx),
      config_(c),
      terms_{termsPipeline(ctx, c, false), termsPipeline(ctx, c, true)},
      solve_(ctx, desc(shaders::track_solve_comp, 3, sizeof(L::TrackParams))),
      groups_(c.track_groups ? c.track_groups : kernels::reduceGroups(ctx)),
      partials_(ctx, size_t(groups_) * VKL_REDUCE_STRIDE),
      state_(ctx, 1, 0, gpu::Memory::HostVisible),
      terms_groups_(ctx, 3, VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT, gpu::Memory::HostVisible) {
  VKL_CHECK(groups_ <= ctx.limits().maxComputeWorkGroupCount[0])
      << "fusion parameter track_groups: " << groups_ << " exceeds the device's "
      << ctx.limits().maxComputeWorkGroupCount[0] << " workgroups per dispatch";
}

TrackingResult Tracker::run(const PreprocessedFrame& frame, const ModelPrediction& model,
                            const Eigen::Isometry3d& T_init) const {
  ctx_.submitAndWait([&](VkCommandBuffer cmd) { record(cmd, frame, model, T_init); }, "track");
  return result(frame, T_init);
}

void Tracker::record(VkCommandBuffer cmd, const PreprocessedFrame& frame, const ModelPrediction& model,
                     const Eigen::Isometry3d& T_init) const {
  L::TrackState init{};
  packTransform(T_init, init.T_world_camera);
  state_.upload(std::span<const L::TrackState>(&init, 1));
  const uint32_t groups[3] = {groups_, 1, 1};
  terms_groups_.upload(groups);
  const Eigen::Isometry3d T_model_world = model.T_world_camera.inverse();
  const float rgb_weight = frame.has_color ? config_.rgb_weight : 0.0f;
  for (int level = kernels::kPyramidLevels - 1; level >= 0; --level) {
    const Intrinsics& K = frame.K[level];
    const int iterations = config_.icp_iterations[size_t(level)];
    for (int it = 0; it < iterations; ++it) {
      L::TrackParams p{};
      packTransform(T_model_world, p.T_model_world);
      p.fx = float(K.fx), p.fy = float(K.fy), p.cx = float(K.cx), p.cy = float(K.cy);
      p.width = uint32_t(K.width), p.height = uint32_t(K.height);
      p.dist_threshold = config_.icp_dist_threshold_m;
      p.cos_angle = float(std::cos(config_.icp_angle_threshold_deg * kDegToRad));
      p.rgb_weight = rgb_weight;
      p.intensity_sigma = config_.intensity_sigma;
      p.min_step = config_.icp_min_step;
      p.groups = groups_;
      p.level_end = it + 1 == iterations;
      p.rgb_count_slot = model.rgb_count_slot[level];
      p.checkerboard = onCheckerboard(config_, level, K.width, K.height);
      p.level = uint32_t(level);
      // Indirect: after a converged step the solve sets 0 workgroups for the rest of the level,
      // which then costs nothing (on lavapipe even a workgroup that does nothing costs time).
      terms_[rgb_weight > 0.0f].dispatchIndirect(
          cmd,
          {frame.vertex[level], frame.normal[level], frame.intensity_gradient[level], model.vertex[level],
           model.normal[level], model.intensity[level], state_, partials_, model.rgb_pixels[level],
           model.rgb_counts[level]},
          p, terms_groups_.raw());
      gpu::computeBarrier(cmd);
      solve_.dispatch(cmd, {partials_, state_, terms_groups_}, p, 1);
      gpu::computeBarrier(cmd);
    }
  }
}

TrackingResult Tracker::result(const PreprocessedFrame& frame, const Eigen::Isometry3d& T_init) const {
  TrackingResult result;
  const L::TrackState state = state_.hostView()[0];
  Eigen::Matrix<float, 3, 4> M;
  std::memcpy(M.data(), state.T_world_camera, sizeof(state.T_world_camera));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(M.leftCols<3>().cast<double>()).normalized().toRotationMatrix();
  T.translation() = M.col(3).cast<double>();
  const kernels::NormalEquations last = kernels::NormalEquationReducer::unpack(
      std::vector<float>(std::begin(state.system), std::end(state.system)));
  // Quality of the last system (the finest level's last iteration).
  result.T_world_camera = T;
  std::copy(std::begin(state.solves), std::end(state.solves), result.steps.begin());
  result.system = last;
  result.photometric_terms = last.secondary_count;
  result.inliers = last.count;
  result.inlier_fraction = frame.valid_pixels ? double(last.count) / frame.valid_pixels : 0.0;
  result.rmse_m = last.count ? std::sqrt(last.weighted_residual_sq / double(last.count)) : 0.0;
  // Condition of J^T J with rotations in radians x metres (the scene's scale): a single plane or
  // a corridor shows up as a near-zero eigenvalue.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(last.JtJ);
  const double emin = eig.eigenvalues().minCoeff(), emax = eig.eigenvalues().maxCoeff();
  result.condition = emin > 0 ? emax / emin : 1e30;
  const Eigen::Isometry3d motion = T_init.inverse() * T;
  const double rot_deg = Eigen::AngleAxisd(motion.linear()).angle() / kDegToRad;
  if (last.count < 6 || result.inlier_fraction < config_.lost_min_inlier_fraction) {
    result.lost = true, result.lost_reason = "too few ICP inliers";
  } else if (result.rmse_m > config_.lost_max_rmse_m) {
    result.lost = true, result.lost_reason = "ICP residual too large";
  } else if (result.condition > config_.lost_max_condition) {
    result.lost = true, result.lost_reason = "ill-conditioned ICP system";
  } else if (motion.translation().norm() > config_.lost_max_translation_m || rot_deg > config_.lost_max_rotation_deg) {
    result.lost = true, result.lost_reason = "implausible motion between frames";
  }
  if (result.lost) result.T_world_camera = T_init;
  return result;
}

}  // namespace vklabel::fusion
