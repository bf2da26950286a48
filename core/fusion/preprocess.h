#pragma once
// The first stage of FusionEngine::processFrame: a host frame to the GPU maps tracking and
// fusion read.
#include "core/fusion/fusion_config.h"
#include "core/fusion/maps.h"
#include "core/gpu/pipeline.h"
#include "core/kernels/depth_kernels.h"
#include "core/types/frame.h"

namespace vklabel::fusion {

class Preprocessor {
 public:
  Preprocessor(const gpu::Context& ctx, const FusionConfig& config);
  // frame (host) -> out (GPU): cutoff, bilateral filter, pyramid, vertex and normal maps, and
  // with colour the intensity pyramid and its gradients. One submission: record + finish.
  void run(const Frame& frame, PreprocessedFrame& out) const;
  // The same in two steps, for a caller that records more work into the same submission
  // (FusionEngine: tracking). record() copies the frame into persistently mapped upload buffers
  // (the submission that last read them must have completed: one frame in flight) and records
  // the kernels; finish() sets out.valid_pixels once the submission has completed.
  void record(VkCommandBuffer cmd, const Frame& frame, PreprocessedFrame& out) const;
  void finish(PreprocessedFrame& out) const;

 private:
  const gpu::Context& ctx_;
  FusionConfig config_;
  kernels::BilateralFilter bilateral_;
  kernels::PyramidDown pyramid_, intensity_pyramid_;
  kernels::VertexNormalMap vertex_normal_;
  gpu::ComputePipeline unpack_, intensity_, intensity_gradient_;
  uint32_t unpack_run_;  // pixels per frame_unpack invocation
  // Host-visible, mapped once: the decoded depth (float) and colour (RGB8 bytes) as read, and
  // frame_unpack's count of pixels with depth.
  mutable gpu::Buffer<float> staged_depth_;
  mutable gpu::Buffer<uint32_t> staged_rgb_, valid_count_;
};

}  // namespace vklabel::fusion
