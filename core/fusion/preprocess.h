#pragma once
// The first stage of FusionEngine::processFrame: a host frame to the GPU maps tracking and
// fusion read.
#include <vector>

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
  // with colour the intensity pyramid and its gradients.
  void run(const Frame& frame, PreprocessedFrame& out) const;

 private:
  const gpu::Context& ctx_;
  FusionConfig config_;
  kernels::BilateralFilter bilateral_;
  kernels::PyramidDown pyramid_, intensity_pyramid_;
  kernels::VertexNormalMap vertex_normal_;
  gpu::ComputePipeline intensity_, intensity_gradient_;
  mutable std::vector<float> depth_;  // per-frame scratch, kept to avoid allocating every frame
  mutable std::vector<uint32_t> rgb_;
};

}  // namespace vklabel::fusion
