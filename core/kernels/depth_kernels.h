#pragma once
// GPU building blocks for per-frame depth preprocessing. Each has a CPU reference that defines
// its semantics (core/kernels/reference, linked by tests only; tests/kernels compares the two).
// Images live in storage buffers, row-major, float metres (0 = missing), as the shaders expect.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "core/gpu/buffer.h"
#include "core/gpu/context.h"
#include "core/gpu/pipeline.h"
#include "core/types/image.h"
#include "core/types/intrinsics.h"

namespace vklabel::kernels {

// Bilateral filter parameters; defaults are KinectFusion's / ElasticFusion's
// (sigma_space 4.5 px, sigma_depth 30 mm, radius 6 px).
struct BilateralConfig {
  int radius = 6;
  float sigma_space_px = 4.5f;
  float sigma_depth_m = 0.03f;
  float depth_min_m = 0.0f;   // depth outside [min, max] is treated as missing
  float depth_max_m = 10.0f;  // ElasticFusion's depth cutoff is 3 m by default; set per log
  // Which window taps are evaluated (bilateral.comp), as the lattice's index (window taps per
  // evaluated tap): 1 every tap (ElasticFusion); 2 those with du + dv even (a checkerboard, half
  // the work); 4 those with du and dv both even (a quarter). The spatial Gaussian (sigma 4.5 px)
  // is still well sampled on either lattice.
  uint32_t lattice = 2;
};

class BilateralFilter {
 public:
  BilateralFilter(const gpu::Context& ctx, const BilateralConfig& config = {});
  void record(VkCommandBuffer cmd, const gpu::Buffer<float>& in, gpu::Buffer<float>& out, int width,
              int height) const;
  const BilateralConfig& config() const { return config_; }

 private:
  BilateralConfig config_;
  uint32_t run_;  // pixels per invocation: 16 on a CPU device (bilateral.comp), else 1
  gpu::ComputePipeline pipeline_;
};

enum class PyramidKind { Depth, Intensity };

// One level down by 2 with a 5x5 binomial kernel; the depth kind is edge-aware
// (ElasticFusion pyrDown: neighbours beyond max_depth_diff of the centre are skipped); the
// intensity kind treats negative values as missing.
class PyramidDown {
 public:
  PyramidDown(const gpu::Context& ctx, PyramidKind kind, float max_depth_diff_m = 0.09f);
  void record(VkCommandBuffer cmd, const gpu::Buffer<float>& in, int in_width, int in_height,
              gpu::Buffer<float>& out) const;
  static int outSize(int in) { return in / 2; }

 private:
  PyramidKind kind_;
  float max_depth_diff_;
  gpu::ComputePipeline pipeline_;
};

// A 3-level pyramid (level 0 = the input): the shape the tracker works on, coarse to fine.
constexpr int kPyramidLevels = 3;
struct PyramidBuffers {
  gpu::Buffer<float> level[kPyramidLevels];
  int width[kPyramidLevels] = {};
  int height[kPyramidLevels] = {};
  PyramidBuffers(const gpu::Context& ctx, int width0, int height0);
};
void recordPyramid(VkCommandBuffer cmd, const PyramidDown& down, PyramidBuffers& pyr);

// Vertex map (xyz, w = 1 valid) and camera-facing normal map from depth.
class VertexNormalMap {
 public:
  explicit VertexNormalMap(const gpu::Context& ctx);
  void record(VkCommandBuffer cmd, const gpu::Buffer<float>& depth, const Intrinsics& K,
              gpu::Buffer<Eigen::Vector4f>& vertices, gpu::Buffer<Eigen::Vector4f>& normals) const;

 private:
  gpu::ComputePipeline pipeline_;
};

}  // namespace vklabel::kernels
