#include "core/kernels/depth_kernels.h"

#include <cmath>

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

float bilateralDepth(const ImageF32& img, int u, int v, const BilateralConfig& c) {
  float d = img.at(u, v);
  return (d >= c.depth_min_m && d <= c.depth_max_m) ? d : 0.0f;
}

// The radius specialises the shader (its window loops unroll), so it is bounded.
uint32_t checkedRadius(int radius) {
  VKL_CHECK(radius >= 0 && radius <= 15) << "bilateral filter: radius must be 0..15 px, got " << radius;
  return uint32_t(radius);
}

Eigen::Vector3f backProject(const Intrinsics& K, int u, int v, float d) {
  return {float((u - K.cx) / K.fx) * d, float((v - K.cy) / K.fy) * d, d};
}
}  // namespace

// ---- bilateral filter ----

BilateralFilter::BilateralFilter(const gpu::Context& ctx, const BilateralConfig& config)
    : config_(config),
      run_(ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 16u : 1u),
      pipeline_(ctx, imageKernel(shaders::bilateral_comp, 2, sizeof(L::BilateralParams),
                                 {{VKL_SPEC_BILATERAL_RUN, run_},
                                  {VKL_SPEC_BILATERAL_RADIUS, checkedRadius(config.radius)},
                                  {VKL_SPEC_BILATERAL_CHECKERBOARD, config.checkerboard ? 1u : 0u}})) {}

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

ImageF32 bilateralFilterReference(const ImageF32& depth, const BilateralConfig& c) {
  ImageF32 out(depth.width, depth.height, 0.0f);
  const float inv_s = 1.0f / (2.0f * c.sigma_space_px * c.sigma_space_px);
  const float inv_d = 1.0f / (2.0f * c.sigma_depth_m * c.sigma_depth_m);
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x) {
      const float centre = bilateralDepth(depth, x, y, c);
      if (centre <= 0.0f) continue;
      float sum = 0.0f, wsum = 0.0f;
      for (int v = std::max(y - c.radius, 0); v <= std::min(y + c.radius, depth.height - 1); ++v)
        for (int u = std::max(x - c.radius, 0); u <= std::min(x + c.radius, depth.width - 1); ++u) {
          if (c.checkerboard && ((u - x) + (v - y)) % 2 != 0) continue;
          const float d = bilateralDepth(depth, u, v, c);
          if (d <= 0.0f) continue;
          const float ds = float((u - x) * (u - x) + (v - y) * (v - y));
          const float dd = d - centre;
          const float w = std::exp(-ds * inv_s - dd * dd * inv_d);
          sum += w * d;
          wsum += w;
        }
      out.at(x, y) = sum / wsum;
    }
  return out;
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

ImageF32 pyramidDownReference(const ImageF32& in, PyramidKind kind, float max_depth_diff_m) {
  static const float kBinomial[5] = {1, 4, 6, 4, 1};
  ImageF32 out(PyramidDown::outSize(in.width), PyramidDown::outSize(in.height), 0.0f);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      const float centre = in.at(2 * x, 2 * y);
      if (kind == PyramidKind::Depth && centre <= 0.0f) continue;
      if (kind == PyramidKind::Intensity && centre < 0.0f) {
        out.at(x, y) = -1.0f;
        continue;
      }
      float sum = 0.0f, wsum = 0.0f;
      for (int dy = -2; dy <= 2; ++dy) {
        const int v = 2 * y + dy;
        if (v < 0 || v >= in.height) continue;
        for (int dx = -2; dx <= 2; ++dx) {
          const int u = 2 * x + dx;
          if (u < 0 || u >= in.width) continue;
          const float val = in.at(u, v);
          if (kind == PyramidKind::Depth && (val <= 0.0f || std::abs(val - centre) > max_depth_diff_m)) continue;
          if (kind == PyramidKind::Intensity && val < 0.0f) continue;
          const float w = kBinomial[dx + 2] * kBinomial[dy + 2];
          sum += w * val;
          wsum += w;
        }
      }
      out.at(x, y) = sum / wsum;
    }
  return out;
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

void vertexNormalReference(const ImageF32& depth, const Intrinsics& K, std::vector<Eigen::Vector4f>& vertices,
                           std::vector<Eigen::Vector4f>& normals) {
  const int w = depth.width, h = depth.height;
  vertices.assign(size_t(w) * h, Eigen::Vector4f::Zero());
  normals.assign(size_t(w) * h, Eigen::Vector4f::Zero());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float d = depth.at(x, y);
      if (d <= 0.0f) continue;
      const size_t i = size_t(y) * w + x;
      const Eigen::Vector3f v00 = backProject(K, x, y, d);
      vertices[i] = Eigen::Vector4f(v00.x(), v00.y(), v00.z(), 1.0f);
      if (x + 1 >= w || y + 1 >= h) continue;
      const float d10 = depth.at(x + 1, y), d01 = depth.at(x, y + 1);
      if (d10 <= 0.0f || d01 <= 0.0f) continue;
      Eigen::Vector3f n = (backProject(K, x + 1, y, d10) - v00).cross(backProject(K, x, y + 1, d01) - v00);
      const float len = n.norm();
      if (len <= 0.0f) continue;
      n /= len;
      if (n.dot(v00) > 0.0f) n = -n;
      normals[i] = Eigen::Vector4f(n.x(), n.y(), n.z(), 1.0f);
    }
}

}  // namespace vklabel::kernels
