#include "core/fusion/maps.h"

#include "core/fusion/layout.h"

namespace vklabel::fusion {

namespace L = fusion::layout;

SurfelStore::SurfelStore(const gpu::Context& ctx, uint32_t cap) : capacity(cap) {
  for (auto& b : buffers) b = gpu::RawBuffer(ctx, VkDeviceSize(cap) * sizeof(L::Surfel));
}

PreprocessedFrame::PreprocessedFrame(const gpu::Context& ctx, const Intrinsics& K0)
    : raw_depth(ctx, size_t(K0.width) * K0.height), filtered(ctx, K0.width, K0.height),
      color(ctx, size_t(K0.width) * K0.height), intensity(ctx, K0.width, K0.height) {
  for (int l = 0; l < kernels::kPyramidLevels; ++l) {
    K[l] = K0.scaled(l);
    const size_t n = size_t(filtered.width[l]) * filtered.height[l];
    K[l].width = filtered.width[l];
    K[l].height = filtered.height[l];
    vertex[l] = Vec4Buffer(ctx, n);
    normal[l] = Vec4Buffer(ctx, n);
    intensity_gradient[l] = Vec4Buffer(ctx, n);
  }
}

ModelPrediction::ModelPrediction(const gpu::Context& ctx, const Intrinsics& K)
    : splat_key(ctx, size_t(K.width) * K.height), index_map(ctx, size_t(K.width) * K.height),
      color(ctx, size_t(K.width) * K.height) {
  int w = K.width, h = K.height;
  for (int l = 0; l < kernels::kPyramidLevels; ++l) {
    vertex[l] = Vec4Buffer(ctx, size_t(w) * h);
    normal[l] = Vec4Buffer(ctx, size_t(w) * h);
    intensity[l] = gpu::Buffer<float>(ctx, size_t(w) * h);
    rgb_pixels[l] = gpu::Buffer<uint32_t>(ctx, size_t(w) * h);
    // Block sums of the compaction: at most one per 4 x VKL_COMPACT_THREADS elements, and the count.
    rgb_counts[l] = gpu::Buffer<uint32_t>(ctx, gpu::divUp(uint32_t(w * h), 4 * VKL_COMPACT_THREADS) + 1);
    rgb_count_slot[l] = VKL_RGB_ALL_PIXELS;
    w /= 2;
    h /= 2;
  }
}

}  // namespace vklabel::fusion
