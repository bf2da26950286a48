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
                       .lattice = c.bilateral_lattice}),
      pyramid_(ctx, kernels::PyramidKind::Depth, 3.0f * c.bilateral_sigma_depth_m),
      intensity_pyramid_(ctx, kernels::PyramidKind::Intensity),
      vertex_normal_(ctx),
      unpack_(ctx, desc(shaders::frame_unpack_comp,
                        {K::TexelFloat, K::TexelUint, K::StorageBuffer, K::StorageBuffer, K::StorageBuffer},
                        sizeof(L::FrameUnpackParams))),
      intensity_(ctx, desc(shaders::intensity_comp, {K::TexelUint, K::StorageBuffer}, sizeof(L::ReduceParams))),
      intensity_gradient_(ctx,
                          desc(shaders::intensity_gradient_comp, {K::TexelFloat, K::StorageBuffer}, sizeof(L::ImageParams))),
      // A CPU device runs an invocation's pixels as a loop and pays per invocation; a GPU wants
      // one pixel per invocation for coalesced loads.
      unpack_run_(ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 64 : 1) {}

void Preprocessor::run(const Frame& frame, PreprocessedFrame& out) const {
  ctx_.submitAndWait([&](VkCommandBuffer cmd) { record(cmd, frame, out); }, "preprocess");
  finish(out);
}

void Preprocessor::record(VkCommandBuffer cmd, const Frame& frame, PreprocessedFrame& out) const {
  const Intrinsics& K = out.K[0];
  VKL_CHECK(frame.depth.width == K.width && frame.depth.height == K.height)
      << "frame " << frame.index << ": depth is " << frame.depth.width << "x" << frame.depth.height
      << ", the fusion engine was set up for " << K.width << "x" << K.height;
  const uint32_t n = uint32_t(K.width) * uint32_t(K.height);
  if (staged_depth_.size() != n) {
    staged_depth_ = gpu::Buffer<float>(ctx_, n, 0, gpu::Memory::HostVisible);
    staged_rgb_ = gpu::Buffer<uint32_t>(ctx_, gpu::divUp(3 * n, 4u), 0, gpu::Memory::HostVisible);
    valid_count_ = gpu::Buffer<uint32_t>(ctx_, 1, 0, gpu::Memory::HostVisible);
  }
  staged_depth_.upload(frame.depth.data);
  out.has_color = !frame.color.empty() && frame.color.width == K.width && frame.color.height == K.height;
  if (out.has_color) staged_rgb_.raw().uploadBytes(frame.color.data.data(), VkDeviceSize(3) * n);
  const uint32_t zero = 0;
  valid_count_.upload(std::span<const uint32_t>(&zero, 1));
  const L::FrameUnpackParams up{n, unpack_run_, out.has_color ? 1u : 0u, config_.depth_cutoff_m};
  unpack_.dispatch(cmd, {staged_depth_, staged_rgb_, out.raw_depth, out.color, valid_count_}, up,
                   divUp(divUp(n, unpack_run_), 64));
  gpu::computeBarrier(cmd);
  bilateral_.record(cmd, out.raw_depth, out.filtered.level[0], K.width, K.height);
  gpu::computeBarrier(cmd);
  kernels::recordPyramid(cmd, pyramid_, out.filtered);
  for (int l = 0; l < kernels::kPyramidLevels; ++l)
    vertex_normal_.record(cmd, out.filtered.level[l], out.K[l], out.vertex[l], out.normal[l]);
  if (out.has_color) {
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
}

void Preprocessor::finish(PreprocessedFrame& out) const { out.valid_pixels = valid_count_.hostView()[0]; }

}  // namespace vklabel::fusion
