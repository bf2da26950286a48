#pragma once
// The fusion engine's stages (ElasticFusion's pipeline, one class each), run in a fixed order
// by FusionEngine::processFrame: Preprocessor -> Tracker -> Fuser -> ModelPredictor.
// All GPU state lives in the stage that owns it; inputs and outputs are explicit.
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "core/fusion/fusion_config.h"
#include "core/gpu/buffer.h"
#include "core/gpu/pipeline.h"
#include "core/kernels/depth_kernels.h"
#include "core/kernels/reduction.h"
#include "core/types/frame.h"
#include "core/types/intrinsics.h"
#include "core/fusion/layout.h"

namespace vklabel::fusion {

using Vec4Buffer = gpu::Buffer<Eigen::Vector4f>;

// Helpers shared by the stages and loop closure: a rigid transform as the 3x4 column-major
// floats the shaders expect (fusion_common.glsl); a pipeline of `buffers` storage buffers.
void packTransform(const Eigen::Isometry3d& T, float out[12]);
gpu::ComputePipelineDesc desc(const gpu::ShaderCode& shader, int buffers, uint32_t push, uint32_t variant = 0);
// With the binding kinds spelled out (texel bindings for the gathers of hot kernels).
gpu::ComputePipelineDesc desc(const gpu::ShaderCode& shader, std::vector<gpu::BindingKind> bindings, uint32_t push,
                              uint32_t variant = 0);

// GPU surfel storage: two buffers used in turn (cleanup compacts from one into the other).
struct SurfelStore {
  SurfelStore(const gpu::Context& ctx, uint32_t capacity);
  gpu::RawBuffer buffers[2];
  int current = 0;
  uint32_t count = 0;
  uint32_t capacity;
  const gpu::RawBuffer& map() const { return buffers[current]; }
  const gpu::RawBuffer& spare() const { return buffers[1 - current]; }
};

// Per-frame inputs on the GPU: filtered pyramids with vertex/normal maps (camera frame) and an
// intensity pyramid for tracking, the raw depth that fusion back-projects for positions (as
// ElasticFusion: unfiltered positions, filtered normals), packed colour.
struct PreprocessedFrame {
  PreprocessedFrame(const gpu::Context& ctx, const Intrinsics& K);
  Intrinsics K[kernels::kPyramidLevels];
  gpu::Buffer<float> raw_depth;
  kernels::PyramidBuffers filtered;
  Vec4Buffer vertex[kernels::kPyramidLevels], normal[kernels::kPyramidLevels];
  gpu::Buffer<uint32_t> color;        // RGB8 per pixel
  kernels::PyramidBuffers intensity;  // [0, 1]; meaningful only when has_color
  Vec4Buffer intensity_gradient[kernels::kPyramidLevels];  // (I, dI/du, dI/dv, 0), intensity_gradient.comp
  bool has_color = false;
  uint32_t valid_pixels = 0;  // level 0 pixels with depth
};

class Preprocessor {
 public:
  Preprocessor(const gpu::Context& ctx, const FusionConfig& config);
  // frame (host) -> out (GPU): cutoff, bilateral filter, pyramid, vertex and normal maps.
  void run(const Frame& frame, PreprocessedFrame& out) const;

 private:
  const gpu::Context& ctx_;
  FusionConfig config_;
  kernels::BilateralFilter bilateral_;
  kernels::PyramidDown pyramid_, intensity_pyramid_;
  kernels::VertexNormalMap vertex_normal_;
  gpu::ComputePipeline intensity_, intensity_gradient_;
  mutable std::vector<float> depth_;     // per-frame scratch, kept to avoid 2 allocations a frame
  mutable std::vector<uint32_t> rgb_;
};

// Predicted model maps at one pose (world frame), as a 3-level pyramid, plus the index map.
struct ModelPrediction {
  ModelPrediction(const gpu::Context& ctx, const Intrinsics& K);
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  // where it was predicted
  gpu::Buffer<uint64_t> splat_key;  // per pixel the winning splat key (predict_splat.comp); all ones: none
  gpu::Buffer<uint32_t> index_map, color;
  Vec4Buffer vertex[kernels::kPyramidLevels], normal[kernels::kPyramidLevels];
  gpu::Buffer<float> intensity[kernels::kPyramidLevels];  // of the surfel colour; -1: nothing predicted
  // Per level the pixels the photometric term uses (track_select.comp, rgb_min_gradient), in
  // pixel order; their count lands in rgb_counts[l][rgb_count_slot[l]]. A level without a
  // threshold has no list (slot VKL_RGB_ALL_PIXELS): the term visits every pixel.
  gpu::Buffer<uint32_t> rgb_pixels[kernels::kPyramidLevels], rgb_counts[kernels::kPyramidLevels];
  uint32_t rgb_count_slot[kernels::kPyramidLevels];  // VKL_RGB_ALL_PIXELS until a prediction lists pixels
};

class ModelPredictor {
 public:
  ModelPredictor(const gpu::Context& ctx, const FusionConfig& config, const Intrinsics& K);
  // surfels (GPU) at T_world_camera -> out; only surfels with confidence >= min_conf that pass
  // `filter` (active by default; loop closure also predicts the inactive model, relocalisation all).
  enum class Filter : uint32_t { Active = 0, Inactive = 1, All = 2 };  // = VKL_PREDICT_*
  // IndexOnly writes only out.index_map (fusion's data association needs nothing else; the other
  // maps keep what they held): no vertex/normal/colour maps, no pyramid.
  enum class Maps { All, IndexOnly };
  // The GPU profile label of a run (`vklabel bench fuse` times the two kinds apart).
  static const char* profileLabel(Maps maps) { return maps == Maps::IndexOnly ? "predict_index" : "predict"; }
  // With mark_inactive_min_conf (Filter::Active only), the splat also marks where the inactive
  // surfels of at least that confidence project, for inactiveCoverageBound.
  void run(const SurfelStore& surfels, const Eigen::Isometry3d& T_world_camera, uint32_t time, float min_conf,
           ModelPrediction& out, Filter filter = Filter::Active, Maps maps = Maps::All,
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

 private:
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
  fusion::layout::PredictParams params(const SurfelStore& surfels, const Eigen::Isometry3d& T_world_camera) const;
  // The gather (and for Maps::All the pyramids and the photometric pixels) after the splat.
  void recordMaps(VkCommandBuffer cmd, const SurfelStore& surfels, const fusion::layout::PredictParams& p,
                  ModelPrediction& out, Maps maps) const;
};

// The share of a width x height image within dilation_px (Chebyshev) of a marked cell
// (VKL_COVERAGE_CELL_PX pixels a side, row-major bits, cells_x per row).
double coverageBound(std::span<const uint32_t> cell_bits, uint32_t cells_x, uint32_t cells_y, int width, int height,
                     int dilation_px);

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

 private:
  const gpu::Context& ctx_;
  FusionConfig config_;
  gpu::ComputePipeline terms_[2], solve_;  // terms_[1]: with the photometric term
  uint32_t groups_;  // kernels::reduceGroups
  gpu::Buffer<float> partials_;
  mutable gpu::Buffer<fusion::layout::TrackState> state_;
  mutable gpu::Buffer<uint32_t> terms_groups_;  // the terms pass's indirect group counts (track_solve.comp)
};

// CPU references of the tracker's GPU passes (tests compare them with tolerances).
// Host copies of one pyramid level's maps, laid out as on the GPU.
// Whether tracking at pyramid `level` of a width x height image takes its ICP and photometric
// rows on the checkerboard (FusionConfig::icp_checkerboard_min_pixels; finest level only).
bool onCheckerboard(const FusionConfig& config, int level, int width, int height);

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

struct FusionStats {
  uint32_t added = 0, removed = 0;
  bool map_full = false;
};

class Fuser {
 public:
  Fuser(const gpu::Context& ctx, const FusionConfig& config, const Intrinsics& K);
  // Frame at its tracked pose into the map; `index` is a prediction at that pose (all active
  // surfels). Updates surfels in place, appends new ones, removes unstable/violating ones.
  FusionStats run(const PreprocessedFrame& frame, const Eigen::Isometry3d& T_world_camera, uint32_t time,
                  const ModelPrediction& index, SurfelStore& surfels) const;
  // The last run's association, for the kernel parity tests: per surfel the claiming pixel
  // (VKL_EMPTY_KEY: none), per pixel 1 = new surfel. (After run, surfels.spare() still holds
  // the map as it was before cleanup: updated surfels, then the appended ones.)
  const gpu::Buffer<uint32_t>& claims() const { return claims_; }
  const gpu::Buffer<uint32_t>& newFlags() const { return new_flags_; }
  // Also for ModelPredictor::refresh: per pixel the surfel it chose or created (its index before
  // cleanup; VKL_EMPTY_KEY: none), and per surfel before cleanup its index after (VKL_EMPTY_KEY:
  // removed), the first surfels.count + added entries.
  const gpu::Buffer<uint32_t>& pixelSurfels() const { return chosen_; }
  const gpu::Buffer<uint32_t>& surfelRemap() const { return keep_; }

 private:
  const gpu::Context& ctx_;
  FusionConfig config_;
  Intrinsics K_;
  gpu::ComputePipeline associate_, update_, append_, cleanup_, gather_;
  kernels::StreamCompaction compaction_;
  // keep_: cleanup's keep flags, then (once compacted) the remap.
  mutable gpu::Buffer<uint32_t> claims_, new_flags_, chosen_, new_sums_, new_pixels_, keep_, keep_sums_, keep_indices_;
};

}  // namespace vklabel::fusion
