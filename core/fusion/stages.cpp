#include "core/fusion/stages.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstring>

#include "core/fusion/layout.h"
#include "core/fusion/shaders.h"

namespace vklabel::fusion {

namespace L = fusion::layout;
using gpu::BindingKind;
using gpu::divUp;

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
// predict_splat.comp: the map read as texels, the keys as storage (atomics); the gather reads
// the keys as texels and writes the maps.
using K = BindingKind;
const std::vector<BindingKind> kSplatBindings{K::TexelUvec4, K::StorageBuffer, K::TexelUint, K::StorageBuffer};
const std::vector<BindingKind> kGatherBindings{K::TexelUvec4,     K::TexelUint,     K::StorageBuffer, K::StorageBuffer,
                                               K::StorageBuffer, K::StorageBuffer, K::StorageBuffer};

// The splat keeps each pixel's winner with a 64-bit atomicMin.
const gpu::Context& withInt64Atomics(const gpu::Context& ctx) {
  VKL_CHECK(ctx.info().int64_atomics) << "model prediction needs a Vulkan device with shaderInt64 and "
                                         "shaderBufferInt64Atomics; '" << ctx.info().name << "' has not";
  return ctx;
}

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

void packTransform(const Eigen::Isometry3d& T, float out[12]) {
  const Eigen::Matrix<float, 3, 4> M = T.matrix().topRows<3>().cast<float>();
  std::memcpy(out, M.data(), 12 * sizeof(float));
}

gpu::ComputePipelineDesc desc(const gpu::ShaderCode& shader, std::vector<BindingKind> bindings, uint32_t push,
                              uint32_t variant) {
  return {shader, std::move(bindings), push, {{VKL_SPEC_VARIANT, variant}}};
}

gpu::ComputePipelineDesc desc(const gpu::ShaderCode& shader, int buffers, uint32_t push, uint32_t variant) {
  return desc(shader, std::vector<BindingKind>(size_t(buffers), BindingKind::StorageBuffer), push, variant);
}

SurfelStore::SurfelStore(const gpu::Context& ctx, uint32_t cap) : capacity(cap) {
  for (auto& b : buffers) b = gpu::RawBuffer(ctx, VkDeviceSize(cap) * sizeof(L::Surfel));
}

PreprocessedFrame::PreprocessedFrame(const gpu::Context& ctx, const Intrinsics& K0)
    : raw_depth(ctx, size_t(K0.width) * K0.height), filtered(ctx, K0.width, K0.height),
      color(ctx, size_t(K0.width) * K0.height), intensity(ctx, K0.width, K0.height) {
  for (int l = 0; l < kernels::kPyramidLevels; ++l) {
    K[l] = K0.scaled(l);
    const size_t n = size_t(filtered.width[l]) * filtered.height[l];
    K[l].width = filtered.width[l];
    K[l].height = filtered.height[l];
    vertex[l] = Vec4Buffer(ctx, n);
    normal[l] = Vec4Buffer(ctx, n);
    intensity_gradient[l] = Vec4Buffer(ctx, n);
  }
}

Preprocessor::Preprocessor(const gpu::Context& ctx, const FusionConfig& c)
    : ctx_(ctx),
      config_(c),
      bilateral_(ctx, {.radius = c.bilateral_radius,
                       .sigma_space_px = c.bilateral_sigma_space_px,
                       .sigma_depth_m = c.bilateral_sigma_depth_m,
                       .depth_min_m = 0.0f,
                       .depth_max_m = c.depth_cutoff_m,
                       .checkerboard = c.bilateral_checkerboard}),
      pyramid_(ctx, kernels::PyramidKind::Depth, 3.0f * c.bilateral_sigma_depth_m),
      intensity_pyramid_(ctx, kernels::PyramidKind::Intensity),
      vertex_normal_(ctx),
      intensity_(ctx, desc(shaders::intensity_comp, {K::TexelUint, K::StorageBuffer}, sizeof(L::ReduceParams))),
      intensity_gradient_(ctx,
                          desc(shaders::intensity_gradient_comp, {K::TexelFloat, K::StorageBuffer}, sizeof(L::ImageParams))) {}

void Preprocessor::run(const Frame& frame, PreprocessedFrame& out) const {
  const Intrinsics& K = out.K[0];
  VKL_CHECK(frame.depth.width == K.width && frame.depth.height == K.height)
      << "frame " << frame.index << ": depth is " << frame.depth.width << "x" << frame.depth.height
      << ", the fusion engine was set up for " << K.width << "x" << K.height;
  std::vector<float>& depth = depth_;
  depth.assign(frame.depth.data.begin(), frame.depth.data.end());
  uint32_t valid = 0;
  for (float& d : depth) {
    if (!(d > 0.0f && d <= config_.depth_cutoff_m)) d = 0.0f;  // cutoff (and NaN) -> missing
    valid += d > 0.0f;
  }
  out.valid_pixels = valid;
  out.raw_depth.upload(depth);
  std::vector<uint32_t>& rgb = rgb_;
  rgb.assign(depth.size(), 0u);
  out.has_color = !frame.color.empty() && frame.color.width == K.width && frame.color.height == K.height;
  if (out.has_color)
    for (size_t i = 0; i < rgb.size(); ++i)
      rgb[i] = uint32_t(frame.color.data[i * 3]) | (uint32_t(frame.color.data[i * 3 + 1]) << 8) |
               (uint32_t(frame.color.data[i * 3 + 2]) << 16);
  out.color.upload(rgb);
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    bilateral_.record(cmd, out.raw_depth, out.filtered.level[0], K.width, K.height);
    gpu::computeBarrier(cmd);
    kernels::recordPyramid(cmd, pyramid_, out.filtered);
    for (int l = 0; l < kernels::kPyramidLevels; ++l)
      vertex_normal_.record(cmd, out.filtered.level[l], out.K[l], out.vertex[l], out.normal[l]);
    if (out.has_color) {
      const uint32_t n = uint32_t(rgb.size());
      intensity_.dispatch(cmd, {out.color, out.intensity.level[0]}, L::ReduceParams{n, 0}, divUp(n, 256));
      gpu::computeBarrier(cmd);
      kernels::recordPyramid(cmd, intensity_pyramid_, out.intensity);
      for (int l = 0; l < kernels::kPyramidLevels; ++l) {
        const auto w = uint32_t(out.intensity.width[l]), h = uint32_t(out.intensity.height[l]);
        intensity_gradient_.dispatch(cmd, {out.intensity.level[l], out.intensity_gradient[l]}, L::ImageParams{w, h},
                                     divUp(w, 16), divUp(h, 16));
      }
    }
    gpu::computeBarrier(cmd);
  }, "preprocess");
}

ModelPrediction::ModelPrediction(const gpu::Context& ctx, const Intrinsics& K)
    : splat_key(ctx, size_t(K.width) * K.height), index_map(ctx, size_t(K.width) * K.height),
      color(ctx, size_t(K.width) * K.height) {
  int w = K.width, h = K.height;
  for (int l = 0; l < kernels::kPyramidLevels; ++l) {
    vertex[l] = Vec4Buffer(ctx, size_t(w) * h);
    normal[l] = Vec4Buffer(ctx, size_t(w) * h);
    intensity[l] = gpu::Buffer<float>(ctx, size_t(w) * h);
    rgb_pixels[l] = gpu::Buffer<uint32_t>(ctx, size_t(w) * h);
    // Block sums of the compaction: at most one per 4 x VKL_COMPACT_THREADS elements, and the count.
    rgb_counts[l] = gpu::Buffer<uint32_t>(ctx, gpu::divUp(uint32_t(w * h), 4 * VKL_COMPACT_THREADS) + 1);
    rgb_count_slot[l] = VKL_RGB_ALL_PIXELS;
    w /= 2;
    h /= 2;
  }
}

ModelPredictor::ModelPredictor(const gpu::Context& ctx, const FusionConfig& c, const Intrinsics& K)
    : ctx_(withInt64Atomics(ctx)),
      config_(c),
      K_(K),
      depth_drop_bits_(splatDepthDropBits(c.splat_depth_tolerance)),
      splat_(ctx, desc(shaders::predict_splat_comp, kSplatBindings, sizeof(L::PredictParams), 0)),
      gather_(ctx, desc(shaders::predict_gather_comp, kGatherBindings, sizeof(L::PredictParams), 0)),
      gather_index_(ctx, desc(shaders::predict_gather_comp, kGatherBindings, sizeof(L::PredictParams), 1)),
      subsample_(ctx, desc(shaders::map_subsample_comp, {K::TexelVec4, K::TexelVec4, K::StorageBuffer, K::StorageBuffer},
                           sizeof(L::PyramidParams))),
      refresh_(ctx, desc(shaders::predict_refresh_comp,
                         {K::TexelUvec4, K::TexelUint, K::TexelUint, K::TexelUint, K::StorageBuffer},
                         sizeof(L::PredictRefreshParams))),
      select_(ctx, desc(shaders::track_select_comp, {K::TexelVec4, K::TexelFloat, K::StorageBuffer},
                        sizeof(L::TrackSelectParams))),
      intensity_pyramid_(ctx, kernels::PyramidKind::Intensity),
      compaction_(ctx),
      rgb_flags_(ctx, size_t(K.width) * K.height),
      cells_x_(divUp(uint32_t(K.width), VKL_COVERAGE_CELL_PX)),
      cells_y_(divUp(uint32_t(K.height), VKL_COVERAGE_CELL_PX)),
      inactive_cells_(ctx, divUp(cells_x_ * cells_y_, 32u), 0, gpu::Memory::HostVisible) {}

L::PredictParams ModelPredictor::params(const SurfelStore& surfels, const Eigen::Isometry3d& T_world_camera) const {
  L::PredictParams p{};
  packTransform(T_world_camera.inverse(), p.T_camera_world);
  p.fx = float(K_.fx), p.fy = float(K_.fy), p.cx = float(K_.cx), p.cy = float(K_.cy);
  p.width = uint32_t(K_.width), p.height = uint32_t(K_.height);
  p.surfels = surfels.count;
  return p;
}

void ModelPredictor::recordMaps(VkCommandBuffer cmd, const SurfelStore& surfels, const L::PredictParams& p,
                                ModelPrediction& out, Maps maps) const {
  (maps == Maps::All ? gather_ : gather_index_)
      .dispatch(cmd,
                {surfels.map(), out.splat_key, out.index_map, out.vertex[0], out.normal[0], out.color,
                 out.intensity[0]},
                p, divUp(p.width, 16), divUp(p.height, 16));
  gpu::computeBarrier(cmd);
  if (maps == Maps::IndexOnly) return;
  uint32_t w = p.width, h = p.height;
  for (int l = 1; l < kernels::kPyramidLevels; ++l) {
    L::PyramidParams pp{w, h, w / 2, h / 2, 0.0f};
    subsample_.dispatch(cmd, {out.vertex[l - 1], out.normal[l - 1], out.vertex[l], out.normal[l]}, pp,
                        divUp(w / 2, 16), divUp(h / 2, 16));
    // Intensity is filtered like the frame's pyramid, so both sides see the same blur.
    intensity_pyramid_.record(cmd, out.intensity[l - 1], int(w), int(h), out.intensity[l]);
    gpu::computeBarrier(cmd);
    w /= 2;
    h /= 2;
  }
  w = p.width, h = p.height;
  for (int l = 0; l < kernels::kPyramidLevels; ++l, w /= 2, h /= 2) {
    // A level without a threshold keeps every pixel: no list (the compaction costs as much as
    // it would save there).
    out.rgb_count_slot[l] = VKL_RGB_ALL_PIXELS;
    if (!(config_.rgb_min_gradient[size_t(l)] > 0.0f)) continue;
    // EF's thresholds are grey levels (0-255) per pixel; the intensities here are [0, 1].
    const L::TrackSelectParams sp{w, h, config_.rgb_min_gradient[size_t(l)] / 255.0f,
                                  onCheckerboard(config_, l, int(w), int(h))};
    select_.dispatch(cmd, {out.vertex[l], out.intensity[l], rgb_flags_}, sp, divUp(w, 16), divUp(h, 16));
    gpu::computeBarrier(cmd);
    compaction_.record(cmd, rgb_flags_, w * h, out.rgb_counts[l], out.rgb_pixels[l]);
    out.rgb_count_slot[l] = compaction_.blocks(w * h);
  }
}

void ModelPredictor::completeMaps(const SurfelStore& surfels, ModelPrediction& out) const {
  const L::PredictParams p = params(surfels, out.T_world_camera);
  ctx_.submitAndWait([&](VkCommandBuffer cmd) { recordMaps(cmd, surfels, p, out, Maps::All); },
                     profileLabel(Maps::All));
}

void ModelPredictor::refresh(const SurfelStore& surfels, const ModelPrediction& index,
                             const gpu::Buffer<uint32_t>& pixel_surfels, const gpu::Buffer<uint32_t>& remap,
                             uint32_t first_new, float min_conf, ModelPrediction& out) const {
  VKL_CHECK(&out != &index) << "ModelPredictor::refresh: the output must not be the index prediction it reads";
  out.T_world_camera = index.T_world_camera;
  const L::PredictParams p = params(surfels, out.T_world_camera);
  const L::PredictRefreshParams rp{p.width * p.height, first_new, min_conf};
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    refresh_.dispatch(cmd, {surfels.map(), index.splat_key, pixel_surfels, remap, out.splat_key}, rp,
                      divUp(rp.pixels, 256));
    gpu::computeBarrier(cmd);
    recordMaps(cmd, surfels, p, out, Maps::All);
  }, profileLabel(Maps::All));
}

void ModelPredictor::run(const SurfelStore& surfels, const Eigen::Isometry3d& T_world_camera, uint32_t time,
                         float min_conf, ModelPrediction& out, Filter filter, Maps maps,
                         std::optional<float> mark_inactive_min_conf) const {
  VKL_CHECK(!mark_inactive_min_conf || filter == Filter::Active)
      << "ModelPredictor::run: inactive surfels are marked only in a prediction of the active model";
  out.T_world_camera = T_world_camera;
  L::PredictParams p = params(surfels, T_world_camera);
  p.time = time;
  p.active_window = config_.active_window;
  p.min_conf = min_conf;
  p.max_splat_px = config_.max_splat_px;
  p.depth_drop_bits = depth_drop_bits_;
  p.surfel_filter = uint32_t(filter);
  p.mark_inactive = mark_inactive_min_conf.has_value();
  p.mark_min_conf = mark_inactive_min_conf.value_or(0.0f);
  p.cells_x = cells_x_;
  marked_T_world_camera_ = mark_inactive_min_conf ? std::optional(T_world_camera) : std::nullopt;
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    out.splat_key.recordFill(cmd, VKL_EMPTY_KEY);
    if (p.mark_inactive) inactive_cells_.recordFill(cmd, 0);
    gpu::computeBarrier(cmd);
    if (surfels.count) {
      splat_.dispatch(cmd, {surfels.map(), out.splat_key, out.splat_key, inactive_cells_}, p,
                      divUp(surfels.count, 256));
      gpu::computeBarrier(cmd);
    }
    recordMaps(cmd, surfels, p, out, maps);
  }, profileLabel(maps));
}

double ModelPredictor::inactiveCoverageBound(const Eigen::Isometry3d& T_world_camera) const {
  VKL_CHECK(marked_T_world_camera_ && marked_T_world_camera_->matrix() == T_world_camera.matrix())
      << "ModelPredictor::inactiveCoverageBound: the last prediction did not mark inactive surfels at this pose";
  const std::span<const uint32_t> bits = inactive_cells_.hostView();
  return coverageBound(bits, cells_x_, cells_y_, K_.width, K_.height, int(std::ceil(config_.max_splat_px)));
}

double coverageBound(std::span<const uint32_t> cell_bits, uint32_t cells_x, uint32_t cells_y, int width, int height,
                     int dilation_px) {
  VKL_CHECK(cell_bits.size() * 32 >= size_t(cells_x) * cells_y) << "coverageBound: too few cell bits";
  const int C = int(VKL_COVERAGE_CELL_PX);
  auto marked = [&](int cx, int cy) {
    const size_t cell = size_t(cy) * cells_x + size_t(cx);
    return (cell_bits[cell >> 5] >> (cell & 31)) & 1u;
  };
  // Per cell row, the pixel columns within dilation_px of one of its marked cells. A pixel row
  // sees the cell rows within dilation_px of it, a range shared by runs of rows: each range's
  // column count is taken once (read on the CPU at every loop check).
  std::vector<uint8_t> near(size_t(cells_y) * size_t(width), 0);
  for (uint32_t cy = 0; cy < cells_y; ++cy)
    for (uint32_t cx = 0; cx < cells_x; ++cx)
      if (marked(int(cx), int(cy)))
        for (int u = std::max(0, int(cx) * C - dilation_px); u < std::min(width, (int(cx) + 1) * C + dilation_px); ++u)
          near[cy * size_t(width) + size_t(u)] = 1;
  size_t covered = 0, range_count = 0;
  int range0 = -1, range1 = -1;
  for (int v = 0; v < height; ++v) {
    const int cy0 = std::max(0, v - dilation_px) / C, cy1 = std::min(height - 1, v + dilation_px) / C;
    if (cy0 != range0 || cy1 != range1) {
      range0 = cy0, range1 = cy1, range_count = 0;
      for (int u = 0; u < width; ++u) {
        bool any = false;
        for (int cy = cy0; cy <= cy1 && !any; ++cy) any = near[size_t(cy) * size_t(width) + size_t(u)];
        range_count += any;
      }
    }
    covered += range_count;
  }
  return double(covered) / (double(width) * height);
}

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
  TrackingResult result;
  L::TrackState init{};
  packTransform(T_init, init.T_world_camera);
  state_.upload(std::span<const L::TrackState>(&init, 1));
  const uint32_t groups[3] = {groups_, 1, 1};
  terms_groups_.upload(groups);
  const Eigen::Isometry3d T_model_world = model.T_world_camera.inverse();
  const float rgb_weight = frame.has_color ? config_.rgb_weight : 0.0f;
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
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
        // which then costs nothing (on lavapipe a workgroup that does nothing costs ~0.1 ms).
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
  }, "track");
  const L::TrackState state = state_.download()[0];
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

Fuser::Fuser(const gpu::Context& ctx, const FusionConfig& c, const Intrinsics& K)
    : ctx_(ctx),
      config_(c),
      K_(K),
      associate_(ctx, desc(shaders::fuse_associate_comp,
                           {K::TexelUvec4, K::TexelUint, K::TexelFloat, K::TexelVec4, K::StorageBuffer, K::StorageBuffer,
                            K::StorageBuffer},
                           sizeof(L::FuseParams))),
      update_(ctx, desc(shaders::fuse_update_comp,
                        {K::StorageBuffer, K::TexelFloat, K::TexelVec4, K::TexelUint, K::TexelUint, K::TexelUvec4,
                         K::TexelUint},
                        sizeof(L::FuseParams))),
      append_(ctx, desc(shaders::fuse_append_comp,
                        {K::StorageBuffer, K::TexelFloat, K::TexelVec4, K::TexelUint, K::TexelUint, K::StorageBuffer,
                         K::StorageBuffer},
                        sizeof(L::FuseParams))),
      cleanup_(ctx, desc(shaders::fuse_cleanup_comp, {K::TexelUvec4, K::TexelFloat, K::StorageBuffer}, sizeof(L::FuseParams))),
      gather_(ctx, desc(shaders::surfel_gather_comp,
                        {K::TexelUvec4, K::StorageBuffer, K::TexelUint, K::StorageBuffer, K::StorageBuffer},
                        sizeof(L::CompactParams))),
      compaction_(ctx) {
  const size_t n = size_t(K.width) * K.height;
  claims_ = gpu::Buffer<uint32_t>(ctx, c.capacity);
  new_flags_ = gpu::Buffer<uint32_t>(ctx, n);
  chosen_ = gpu::Buffer<uint32_t>(ctx, n);
  // Counters the CPU reads every frame live in host-visible memory.
  new_sums_ = gpu::Buffer<uint32_t>(ctx, compaction_.blocks(uint32_t(n)) + 1, 0, gpu::Memory::HostVisible);
  new_pixels_ = gpu::Buffer<uint32_t>(ctx, n);
  keep_ = gpu::Buffer<uint32_t>(ctx, c.capacity);
  keep_sums_ = gpu::Buffer<uint32_t>(ctx, compaction_.blocks(c.capacity) + 1, 0, gpu::Memory::HostVisible);
  keep_indices_ = gpu::Buffer<uint32_t>(ctx, c.capacity);
}

FusionStats Fuser::run(const PreprocessedFrame& frame, const Eigen::Isometry3d& T_world_camera, uint32_t time,
                       const ModelPrediction& index, SurfelStore& surfels) const {
  VKL_CHECK(surfels.capacity <= config_.capacity)
      << "fusion: a map of " << surfels.capacity << " surfels for a fuser set up for " << config_.capacity;
  FusionStats stats;
  L::FuseParams p{};
  packTransform(T_world_camera, p.T_world_camera);
  p.fx = float(K_.fx), p.fy = float(K_.fy), p.cx = float(K_.cx), p.cy = float(K_.cy);
  p.width = uint32_t(K_.width), p.height = uint32_t(K_.height);
  p.surfels = surfels.count;
  p.time = time;
  p.depth_window = config_.fuse_depth_window_m;
  p.cos_angle = float(std::cos(config_.fuse_angle_threshold_deg * kDegToRad));
  p.conf_threshold = config_.confidence_threshold;
  p.unstable_window = config_.unstable_window;
  p.capacity = surfels.capacity;
  p.active_window = config_.active_window;
  p.max_depth = config_.depth_cutoff_m;
  const uint32_t npix = p.width * p.height;
  p.count_slot = compaction_.blocks(npix);
  // Association, update and the new-pixel compaction in one submission.
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    claims_.recordFill(cmd, VKL_EMPTY_KEY, surfels.count);  // only claims of existing surfels are read
    gpu::computeBarrier(cmd);
    associate_.dispatch(cmd,
                        {surfels.map(), index.index_map, frame.raw_depth, frame.normal[0], claims_, new_flags_, chosen_},
                        p, divUp(p.width, 16), divUp(p.height, 16));
    gpu::computeBarrier(cmd);
    if (surfels.count)
      update_.dispatch(cmd,
                       {surfels.map(), frame.raw_depth, frame.normal[0], frame.color, claims_, surfels.map(), chosen_},
                       p, divUp(npix, 256));
    compaction_.record(cmd, new_flags_, npix, new_sums_, new_pixels_);
    append_.dispatch(cmd,
                     {surfels.map(), frame.raw_depth, frame.normal[0], frame.color, new_pixels_, new_sums_, chosen_},
                     p, divUp(npix, 256));
    gpu::computeBarrier(cmd);
  }, "fuse");
  const uint32_t new_count = new_sums_.download(1, p.count_slot)[0];
  const uint32_t room = surfels.capacity - surfels.count;
  stats.added = std::min(new_count, room);
  stats.map_full = new_count > room;
  surfels.count += stats.added;

  // Cleanup: mark, compact stably into the spare buffer, swap.
  p.surfels = surfels.count;
  const uint32_t n = surfels.count;
  const L::CompactParams cp{n, compaction_.blocks(n)};
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    cleanup_.dispatch(cmd, {surfels.map(), frame.raw_depth, keep_}, p, divUp(std::max(n, 1u), 256));
    gpu::computeBarrier(cmd);
    compaction_.record(cmd, keep_, n, keep_sums_, keep_indices_);
    keep_.recordFill(cmd, VKL_EMPTY_KEY, n);  // the flags are spent: keep_ becomes the remap
    gpu::computeBarrier(cmd);
    gather_.dispatch(cmd, {surfels.map(), surfels.spare(), keep_indices_, keep_sums_, keep_}, cp,
                     divUp(std::max(n, 1u), 256));
    gpu::computeBarrier(cmd);
  }, "cleanup");
  const uint32_t kept = keep_sums_.download(1, cp.blocks)[0];
  stats.removed = n - kept;
  surfels.count = kept;
  surfels.current = 1 - surfels.current;
  return stats;
}

}  // namespace vklabel::fusion
