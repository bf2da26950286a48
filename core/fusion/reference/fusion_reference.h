#pragma once
// CPU references of the model-prediction and fusion kernels (predict_splat, predict_gather,
// predict_refresh, map_subsample, intensity, fuse_associate, fuse_update, fuse_append, fuse_cleanup,
// surfel_gather): the same association rules, thresholds and encodings (half-float
// confidence/radius, octahedral normals, RGB8) in float, one function per kernel pass. They
// define what the GPU computes; tests/fusion/{predict,fuse}_parity_test.cpp compare them with
// tolerances. Maps are row-major, pixel = v * width + u, as on the GPU.
#include <Eigen/Geometry>
#include <vector>

#include "core/fusion/fusion_config.h"
#include "core/fusion/fuse.h"
#include "core/types/intrinsics.h"
#include "core/fusion/layout.h"
#include "core/fusion/surfel_codec.h"

namespace vklabel::fusion {

using fusion::layout::Surfel;

// ---- Encodings beyond the surfel codec (core/fusion/surfel_codec.h) ----
float luma(uint32_t rgb8);  // BT.601, [0, 1]

// ---- Model prediction (ModelPredictor::run) ----
// Which surfels are predicted and where (PredictParams).
struct PredictView {
  Intrinsics K;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  uint32_t time = 0;
  float min_conf = 0.0f;
  FusionConfig config;  // active_window, max_splat_px, splat_depth_tolerance
};
// predict_splat.comp: per pixel the smallest key (ray depth's float bits >> depth_drop_bits) << 32
// | centre distance in 1/16 px << 26 | index, over the predicted surfels whose disc meets the
// pixel's ray; all ones where none does.
std::vector<uint64_t> splatKeysReference(const std::vector<Surfel>& surfels, const PredictView& view);

// Predicted maps of one level, laid out as ModelPrediction's buffers.
struct PredictedMaps {
  std::vector<uint32_t> index;              // surfel index, VKL_EMPTY_KEY: nothing predicted
  std::vector<Eigen::Vector4f> vertex, normal;  // world frame, w = 1 valid, 0 empty
  std::vector<uint32_t> color;              // RGB8, 0 empty
  std::vector<float> intensity;             // luma of the colour, -1 empty
};
// predict_gather.comp: the maps at level 0 from the splat keys' low words (centre distance << 26 |
// index; a surfel index alone is such a word).
PredictedMaps predictGatherReference(const std::vector<Surfel>& surfels, const std::vector<uint32_t>& keys,
                                     const PredictView& view);
// predict_refresh.comp (ModelPredictor::refresh): per pixel the surfel index (after cleanup) it
// predicts, or VKL_EMPTY_KEY: its own new surfel (pixel_surfels >= first_new) if kept and at
// least min_conf confident, else the splat key's winner on the same terms. `surfels` is the map
// after cleanup, `keys` the splat keys' low words, pixel_surfels and remap as Fuser's.
std::vector<uint32_t> predictRefreshReference(const std::vector<Surfel>& surfels, const std::vector<uint32_t>& keys,
                                              const std::vector<uint32_t>& pixel_surfels,
                                              const std::vector<uint32_t>& remap, uint32_t first_new, float min_conf);
// map_subsample.comp: level l+1 takes pixel (2x, 2y) of level l (width x height). With
// Intrinsics::scaled(), level-(l+1) pixel x is level-l coordinate 2x + 0.5, so the sampled
// vertex lies on the ray half a level-l pixel up-left of the pixel's own (on the surface, so
// point-to-plane residuals are unaffected).
void mapSubsampleReference(const std::vector<Eigen::Vector4f>& vertex, const std::vector<Eigen::Vector4f>& normal,
                           int width, int height, std::vector<Eigen::Vector4f>& vertex_out,
                           std::vector<Eigen::Vector4f>& normal_out);
// intensity.comp: luma per pixel of packed RGB8.
std::vector<float> intensityReference(const std::vector<uint32_t>& rgb8);

// ---- Fusion (Fuser::run) ----
// The frame and pose the fuser sees (FuseParams); maps are level 0, camera frame.
struct FuseView {
  Intrinsics K;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  uint32_t time = 0;
  FusionConfig config;  // fuse_depth_window_m, fuse_angle_threshold_deg, confidence_threshold,
                        // unstable_window, depth_cutoff_m
  uint32_t capacity = 0;
  std::vector<Eigen::Vector4f> raw_vertex, normal;  // raw-depth vertices, filtered normals
  std::vector<uint32_t> color;                      // RGB8
};
struct Association {
  std::vector<uint32_t> claims;     // per surfel: the smallest pixel that chose it, or VKL_EMPTY_KEY
  std::vector<uint32_t> new_flags;  // per pixel: 1 = valid and unexplained (becomes a new surfel)
  std::vector<uint32_t> chosen;     // per pixel: the surfel it chose, or VKL_EMPTY_KEY
};
// fuse_associate.comp: per valid pixel the most confident compatible surfel of the index map's
// 3x3 neighbourhood (within depth_window along the ray, normals within the angle; ties: nearest
// the ray).
Association fuseAssociateReference(const std::vector<Surfel>& surfels, const std::vector<uint32_t>& index_map,
                                   const FuseView& view);
// fuse_update.comp: each claimed surfel averaged with its pixel's measurement.
void fuseUpdateReference(std::vector<Surfel>& surfels, const std::vector<uint32_t>& claims, const FuseView& view);
// fuse_append.comp (after the stable compaction of new_flags): a surfel per flagged pixel in
// pixel order, appended while there is room; returns how many were added.
uint32_t fuseAppendReference(std::vector<Surfel>& surfels, const std::vector<uint32_t>& new_flags,
                             const FuseView& view);
// Fuser::pixelSurfels: the association's chosen surfels, and at each flagged pixel (in pixel
// order) the surfel fuse_append created, first_new + rank, for the first `added` of them.
std::vector<uint32_t> pixelSurfelsReference(const Association& a, uint32_t first_new, uint32_t added);
// fuse_cleanup.comp: keep flags (0: unstable and too old, or a free-space violation).
std::vector<uint32_t> fuseCleanupReference(const std::vector<Surfel>& surfels, const FuseView& view);
// surfel_gather.comp (after the stable compaction of keep): the kept surfels in order.
std::vector<Surfel> surfelGatherReference(const std::vector<Surfel>& surfels, const std::vector<uint32_t>& keep);
// surfel_gather.comp's remap (Fuser::surfelRemap): per surfel its index among the kept ones, or
// VKL_EMPTY_KEY where keep is 0.
std::vector<uint32_t> surfelRemapReference(const std::vector<uint32_t>& keep);
// Fuser::run: associate, update, append, cleanup, gather.
FusionStats fuseReference(std::vector<Surfel>& surfels, const std::vector<uint32_t>& index_map, const FuseView& view);

}  // namespace vklabel::fusion
