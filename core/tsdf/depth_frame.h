#pragma once
// One RGB-D frame on the device as the TSDF stages read it: metric depth and RGB8 colour per
// pixel, with the camera. Buffers are reused from frame to frame.
#include <Eigen/Geometry>
#include <cstdint>

#include "core/gpu/buffer.h"
#include "core/tsdf/layout.h"
#include "core/tsdf/tsdf_config.h"
#include "core/types/frame.h"
#include "core/types/intrinsics.h"

namespace vklabel::tsdf {

class DepthFrame {
 public:
  DepthFrame(const gpu::Context& ctx, const Intrinsics& K);
  // Throws, naming the frame, when its depth is not K's size or its colour not the depth's.
  void upload(const Frame& frame);
  const Intrinsics& intrinsics() const { return K_; }
  bool hasColor() const { return has_color_; }
  const gpu::Buffer<float>& depth() const { return depth_; }      // metres, 0: none
  const gpu::Buffer<uint32_t>& color() const { return color_; }  // r | g << 8 | b << 16
  // The push constants of a frame at T_world_camera; `frame` numbers the integration.
  layout::FrameParams params(const Eigen::Isometry3d& T_world_camera, uint32_t frame, const TsdfConfig& config) const;

 private:
  Intrinsics K_;
  bool has_color_ = false;
  gpu::Buffer<float> depth_;
  gpu::Buffer<uint32_t> color_;
  std::vector<uint32_t> packed_;  // staging for the colour
};

}  // namespace vklabel::tsdf
