#pragma once
// Model prediction (ElasticFusion's IndexMap): the surfel map splatted at a pose into the maps
// tracking and fusion compare a frame with.
#include <Eigen/Geometry>
#include <optional>
#include <span>

#include "core/fusion/fusion_config.h"
#include "core/fusion/layout.h"
#include "core/fusion/maps.h"
#include "core/gpu/pipeline.h"
#include "core/kernels/depth_kernels.h"
#include "core/kernels/reduction.h"

namespace vklabel::fusion {

class ModelPredictor {
 public:
  ModelPredictor(const gpu::Context& ctx, const FusionConfig& config, const Intrinsics& K);
  // Which surfels a prediction shows: active by default; loop closure also predicts the
  // inactive model, relocalisation all.
  enum class Filter : uint32_t { Active = 0, Inactive = 1, All = 2 };  // = VKL_PREDICT_*
  // IndexOnly writes only out.index_map (fusion's data association needs nothing else; the other
  // maps keep what they held): no vertex/normal/colour maps, no pyramid.
  enum class Maps { All, IndexOnly };
  // The GPU profile label of a run (`vklabel bench fuse` times the two kinds apart).
  static const char* profileLabel(Maps maps) { return maps == Maps::IndexOnly ? "predict_index" : "predict"; }
  // surfels (GPU) at T_world_camera -> out; only surfels with confidence >= min_conf that pass
  // `filter`. With mark_inactive_min_conf (Filter::Active only), the splat also marks where the
  // inactive surfels of at least that confidence project, for inactiveCoverageBound.
  void run(const SurfelStore& surfels, const Eigen::Isometry3d& T_world_camera, uint32_t time, float min_conf,
           ModelPrediction& out, Filter filter = Filter::Active, Maps maps = Maps::All,
           std::optional<float> mark_inactive_min_conf = std::nullopt) const;
  // run() recorded into a caller's submission (FusionEngine: with fusion); out is complete, and
  // inactiveCoverageBound readable, once that submission has completed.
  void record(VkCommandBuffer cmd, const SurfelStore& surfels, const Eigen::Isometry3d& T_world_camera, uint32_t time,
              float min_conf, ModelPrediction& out, Filter filter = Filter::Active, Maps maps = Maps::All,
              std::optional<float> mark_inactive_min_conf = std::nullopt) const;
  // After a run that marked inactive surfels at T_world_camera: an upper bound on the share of
  // the image an inactive prediction there (Filter::Inactive, the same confidence) covers, for
  // the surfels unchanged or removed since (loop closure rejects most checks on it, without
  // splatting the inactive model).
  double inactiveCoverageBound(const Eigen::Isometry3d& T_world_camera) const;
  // The rest of an IndexOnly prediction (the map unchanged since): the same maps as Maps::All,
  // gathered from the splat keys the prediction left in `out`.
  void completeMaps(const SurfelStore& surfels, ModelPrediction& out) const;
  // The tracking prediction after fusion, from fusion's own IndexOnly prediction `index` at the
  // same pose instead of a second splat (predict_refresh.comp): each pixel predicts, with its
  // fused values, the surfel it created this frame (index >= first_new before cleanup, from
  // Fuser::pixelSurfels), else the splat's winner, at its index after cleanup
  // (Fuser::surfelRemap); surfels removed by cleanup or below min_conf are not predicted. All
  // maps, as run(); out's splat_key then holds bare surfel indices. What a second splat would
  // differ in: a new surfel covers only its pixel, and a winner below min_conf hides a confident
  // surface (often coplanar) rather than letting it through.
  void refresh(const SurfelStore& surfels, const ModelPrediction& index, const gpu::Buffer<uint32_t>& pixel_surfels,
               const gpu::Buffer<uint32_t>& remap, uint32_t first_new, float min_conf, ModelPrediction& out) const;
  // refresh() recorded into a caller's submission (FusionEngine: after fusion's cleanup).
  void recordRefresh(VkCommandBuffer cmd, const SurfelStore& surfels, const ModelPrediction& index,
                     const gpu::Buffer<uint32_t>& pixel_surfels, const gpu::Buffer<uint32_t>& remap,
                     uint32_t first_new, float min_conf, ModelPrediction& out) const;

 private:
  fusion::layout::PredictParams params(const SurfelStore& surfels, const Eigen::Isometry3d& T_world_camera) const;
  // The gather (and for Maps::All the pyramids and the photometric pixels) after the splat.
  void recordMaps(VkCommandBuffer cmd, const SurfelStore& surfels, const fusion::layout::PredictParams& p,
                  ModelPrediction& out, Maps maps) const;

  const gpu::Context& ctx_;
  FusionConfig config_;
  Intrinsics K_;
  uint32_t depth_drop_bits_;  // splatDepthDropBits(splat_depth_tolerance), once
  gpu::ComputePipeline splat_, gather_, gather_index_, subsample_, refresh_, select_;
  kernels::PyramidDown intensity_pyramid_;
  kernels::StreamCompaction compaction_;
  mutable gpu::Buffer<uint32_t> rgb_flags_;  // track_select.comp's output, one level at a time
  uint32_t cells_x_, cells_y_;               // VKL_COVERAGE_CELL_PX cells of the image
  gpu::Buffer<uint32_t> inactive_cells_;     // one bit per cell (predict_splat.comp's markInactive)
  mutable std::optional<Eigen::Isometry3d> marked_T_world_camera_;  // the pose of the last marking run
};

// The share of a width x height image within dilation_px (Chebyshev) of a marked cell
// (VKL_COVERAGE_CELL_PX pixels a side, row-major bits, cells_x per row).
double coverageBound(std::span<const uint32_t> cell_bits, uint32_t cells_x, uint32_t cells_y, int width, int height,
                     int dilation_px);

}  // namespace vklabel::fusion
