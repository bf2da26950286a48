#pragma once
// The GPU data the fusion stages pass each other: the surfel map, a preprocessed frame and a
// model prediction. Plain storage; the stages (preprocess.h, predict.h, track.h, fuse.h) fill
// and read them.
#include <Eigen/Geometry>

#include "core/gpu/buffer.h"
#include "core/kernels/depth_kernels.h"
#include "core/kernels/reduction.h"
#include "core/types/intrinsics.h"

namespace vklabel::fusion {

using Vec4Buffer = gpu::Buffer<Eigen::Vector4f>;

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

}  // namespace vklabel::fusion
