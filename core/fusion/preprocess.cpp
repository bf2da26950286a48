#include "core/fusion/preprocess.h"

#include "core/fusion/layout.h"
#include "core/fusion/detail/pipeline_desc.h"
#include "core/fusion/shaders.h"

namespace vklabel::fusion {

namespace L = fusion::layout;
using gpu::divUp;
using K = gpu::BindingKind;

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

}  // namespace vklabel::fusion
