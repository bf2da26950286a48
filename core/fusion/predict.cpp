#include "core/fusion/predict.h"

#include <cmath>

#include "core/fusion/layout.h"
#include "core/fusion/detail/pipeline_desc.h"
#include "core/fusion/shaders.h"
#include "core/fusion/track.h"

namespace vklabel::fusion {

namespace L = fusion::layout;
using gpu::divUp;

namespace {

using K = gpu::BindingKind;

// predict_splat.comp: the map read as texels, the keys as storage (atomics); the gather reads
// the keys as texels and writes the maps.
const std::vector<K> kSplatBindings{K::TexelUvec4, K::StorageBuffer, K::TexelUint, K::StorageBuffer};
const std::vector<K> kGatherBindings{K::TexelUvec4,     K::TexelUint,     K::StorageBuffer, K::StorageBuffer,
                                     K::StorageBuffer, K::StorageBuffer, K::StorageBuffer};

// The splat keeps each pixel's winner with a 64-bit atomicMin.
const gpu::Context& withInt64Atomics(const gpu::Context& ctx) {
  VKL_CHECK(ctx.info().int64_atomics) << "model prediction needs a Vulkan device with shaderInt64 and "
                                         "shaderBufferInt64Atomics; '" << ctx.info().name << "' has not";
  return ctx;
}

}  // namespace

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
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    recordRefresh(cmd, surfels, index, pixel_surfels, remap, first_new, min_conf, out);
  }, profileLabel(Maps::All));
}

void ModelPredictor::recordRefresh(VkCommandBuffer cmd, const SurfelStore& surfels, const ModelPrediction& index,
                                   const gpu::Buffer<uint32_t>& pixel_surfels, const gpu::Buffer<uint32_t>& remap,
                                   uint32_t first_new, float min_conf, ModelPrediction& out) const {
  VKL_CHECK(&out != &index) << "ModelPredictor::refresh: the output must not be the index prediction it reads";
  out.T_world_camera = index.T_world_camera;
  const L::PredictParams p = params(surfels, out.T_world_camera);
  const L::PredictRefreshParams rp{p.width * p.height, first_new, min_conf};
  refresh_.dispatch(cmd, {surfels.map(), index.splat_key, pixel_surfels, remap, out.splat_key}, rp,
                    divUp(rp.pixels, 256));
  gpu::computeBarrier(cmd);
  recordMaps(cmd, surfels, p, out, Maps::All);
}

void ModelPredictor::run(const SurfelStore& surfels, const Eigen::Isometry3d& T_world_camera, uint32_t time,
                         float min_conf, ModelPrediction& out, Filter filter, Maps maps,
                         std::optional<float> mark_inactive_min_conf) const {
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    record(cmd, surfels, T_world_camera, time, min_conf, out, filter, maps, mark_inactive_min_conf);
  }, profileLabel(maps));
}

void ModelPredictor::record(VkCommandBuffer cmd, const SurfelStore& surfels, const Eigen::Isometry3d& T_world_camera,
                            uint32_t time, float min_conf, ModelPrediction& out, Filter filter, Maps maps,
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
  out.splat_key.recordFill(cmd, VKL_EMPTY_KEY);
  if (p.mark_inactive) inactive_cells_.recordFill(cmd, 0);
  gpu::computeBarrier(cmd);
  if (surfels.count) {
    splat_.dispatch(cmd, {surfels.map(), out.splat_key, out.splat_key, inactive_cells_}, p, divUp(surfels.count, 256));
    gpu::computeBarrier(cmd);
  }
  recordMaps(cmd, surfels, p, out, maps);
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

}  // namespace vklabel::fusion
