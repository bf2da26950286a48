#include "core/kernels/depth_kernels.h"

#include "core/kernels/layout.h"
#include "core/kernels/shaders.h"

namespace vklabel::kernels {

namespace L = kernels::layout;
using gpu::BindingKind;
using gpu::divUp;

namespace {
constexpr uint32_t kTile = 16;  // 16x16 threads per workgroup for image kernels

// Image-shaped kernels read their input image (binding 0) as texels and write storage buffers.
gpu::ComputePipelineDesc imageKernel(const gpu::ShaderCode& shader, int buffers, uint32_t push_bytes,
                                     std::vector<gpu::SpecConstant> extra = {}) {
  gpu::ComputePipelineDesc d;
  d.shader = shader;
  d.bindings.assign(size_t(buffers), BindingKind::StorageBuffer);
  d.bindings[0] = BindingKind::TexelFloat;
  d.push_constant_bytes = push_bytes;
  d.spec_constants = {{VKL_SPEC_WORKGROUP_X, kTile}, {VKL_SPEC_WORKGROUP_Y, kTile}};
  d.spec_constants.insert(d.spec_constants.end(), extra.begin(), extra.end());
  return d;
}

// The radius specialises the shader (its window loops unroll), so it is bounded.
uint32_t checkedRadius(int radius) {
  VKL_CHECK(radius >= 0 && radius <= 15) << "bilateral filter: radius must be 0..15 px, got " << radius;
  return uint32_t(radius);
}

uint32_t checkedLattice(uint32_t lattice) {
  VKL_CHECK(lattice == 1 || lattice == 2 || lattice == 4)
      << "bilateral filter: the tap lattice must be 1 (every tap), 2 (du + dv even) or 4 (du and dv even), got "
      << lattice;
  return lattice;
}
}  // namespace

// ---- bilateral filter ----

BilateralFilter::BilateralFilter(const gpu::Context& ctx, const BilateralConfig& config)
    : config_(config),
      run_(ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 16u : 1u),
      pipeline_(ctx, imageKernel(shaders::bilateral_comp, 2, sizeof(L::BilateralParams),
                                 {{VKL_SPEC_BILATERAL_RUN, run_},
                                  {VKL_SPEC_BILATERAL_RADIUS, checkedRadius(config.radius)},
                                  {VKL_SPEC_BILATERAL_LATTICE, checkedLattice(config.lattice)}})) {}

void BilateralFilter::record(VkCommandBuffer cmd, const gpu::Buffer<float>& in, gpu::Buffer<float>& out,
                             int width, int height) const {
  L::BilateralParams p{uint32_t(width),
                       uint32_t(height),
                       1.0f / (2.0f * config_.sigma_space_px * config_.sigma_space_px),
                       1.0f / (2.0f * config_.sigma_depth_m * config_.sigma_depth_m),
                       config_.depth_min_m,
                       config_.depth_max_m};
  pipeline_.dispatch(cmd, {in, out}, p, divUp(uint32_t(width), kTile * run_), divUp(uint32_t(height), kTile));
}

// ---- pyramid ----

PyramidDown::PyramidDown(const gpu::Context& ctx, PyramidKind kind, float max_depth_diff_m)
    : kind_(kind),
      max_depth_diff_(max_depth_diff_m),
      pipeline_(ctx, imageKernel(shaders::pyramid_comp, 2, sizeof(L::PyramidParams),
                                 {{VKL_SPEC_VARIANT, kind == PyramidKind::Depth ? uint32_t(VKL_PYRAMID_DEPTH)
                                                                                : uint32_t(VKL_PYRAMID_INTENSITY)}})) {}

void PyramidDown::record(VkCommandBuffer cmd, const gpu::Buffer<float>& in, int in_width, int in_height,
                         gpu::Buffer<float>& out) const {
  const uint32_t ow = uint32_t(outSize(in_width)), oh = uint32_t(outSize(in_height));
  VKL_CHECK(out.size() >= size_t(ow) * oh) << "pyramid output buffer too small";
  L::PyramidParams p{uint32_t(in_width), uint32_t(in_height), ow, oh, max_depth_diff_};
  pipeline_.dispatch(cmd, {in, out}, p, divUp(ow, kTile), divUp(oh, kTile));
}

PyramidBuffers::PyramidBuffers(const gpu::Context& ctx, int width0, int height0) {
  int w = width0, h = height0;
  for (int l = 0; l < kPyramidLevels; ++l) {
    width[l] = w;
    height[l] = h;
    level[l] = gpu::Buffer<float>(ctx, size_t(w) * h);
    w = PyramidDown::outSize(w);
    h = PyramidDown::outSize(h);
  }
}

void recordPyramid(VkCommandBuffer cmd, const PyramidDown& down, PyramidBuffers& pyr) {
  for (int l = 1; l < kPyramidLevels; ++l) {
    down.record(cmd, pyr.level[l - 1], pyr.width[l - 1], pyr.height[l - 1], pyr.level[l]);
    gpu::computeBarrier(cmd);
  }
}

// ---- vertex and normal maps ----

VertexNormalMap::VertexNormalMap(const gpu::Context& ctx)
    : pipeline_(ctx, imageKernel(shaders::vertex_normal_comp, 3, sizeof(L::VertexNormalParams))) {}

void VertexNormalMap::record(VkCommandBuffer cmd, const gpu::Buffer<float>& depth, const Intrinsics& K,
                             gpu::Buffer<Eigen::Vector4f>& vertices, gpu::Buffer<Eigen::Vector4f>& normals) const {
  const size_t n = size_t(K.width) * K.height;
  VKL_CHECK(depth.size() >= n && vertices.size() >= n && normals.size() >= n)
      << "vertex/normal buffers smaller than the " << K.width << "x" << K.height << " image";
  L::VertexNormalParams p{uint32_t(K.width), uint32_t(K.height), float(K.fx), float(K.fy), float(K.cx),
                          float(K.cy)};
  pipeline_.dispatch(cmd, {depth, vertices, normals}, p, divUp(uint32_t(K.width), kTile),
                     divUp(uint32_t(K.height), kTile));
}

}  // namespace vklabel::kernels
