#include "core/tsdf/depth_frame.h"

#include <cstring>

#include "core/types/error.h"

namespace vklabel::tsdf {

DepthFrame::DepthFrame(const gpu::Context& ctx, const Intrinsics& K)
    : K_(K), depth_(ctx, size_t(K.width) * K.height), color_(ctx, size_t(K.width) * K.height) {}

void DepthFrame::upload(const Frame& f) {
  VKL_CHECK(f.depth.width == K_.width && f.depth.height == K_.height)
      << "frame " << f.index << ": depth is " << f.depth.width << "x" << f.depth.height << " but the camera is "
      << K_.width << "x" << K_.height << " (check the log's camera file)";
  depth_.upload(f.depth.data);
  has_color_ = !f.color.empty();
  if (!has_color_) return;
  VKL_CHECK(f.color.width == f.depth.width && f.color.height == f.depth.height)
      << "frame " << f.index << ": colour is " << f.color.width << "x" << f.color.height << " but depth is "
      << f.depth.width << "x" << f.depth.height << " (register colour to depth first)";
  packed_.resize(f.color.pixels());
  const uint8_t* c = f.color.data.data();
  for (size_t i = 0; i < packed_.size(); ++i, c += 3) packed_[i] = c[0] | (c[1] << 8) | (c[2] << 16);
  color_.upload(packed_);
}

layout::FrameParams DepthFrame::params(const Eigen::Isometry3d& T_world_camera, uint32_t frame,
                                       const TsdfConfig& config) const {
  layout::FrameParams p{};
  const Eigen::Matrix<float, 3, 4> M = T_world_camera.matrix().topRows<3>().cast<float>();
  std::memcpy(p.T_world_camera, M.data(), sizeof(p.T_world_camera));
  p.fx = float(K_.fx), p.fy = float(K_.fy), p.cx = float(K_.cx), p.cy = float(K_.cy);
  p.width = uint32_t(K_.width), p.height = uint32_t(K_.height);
  p.frame = frame;
  p.has_color = has_color_ ? 1 : 0;
  p.alloc_stride = allocationStride(config, K_);
  return p;
}

}  // namespace vklabel::tsdf
