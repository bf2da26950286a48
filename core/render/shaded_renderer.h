#pragma once
// Shaded RGB-D rendering of textured meshes (the synthetic log generator's camera): colour with
// Lambert shading, exact camera depth, per-pixel instance ids and albedo luminance. Headless,
// one graphics pass per frame with a z-buffer.
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "core/gpu/context.h"
#include "core/types/image.h"
#include "core/types/intrinsics.h"
#include "core/types/mesh.h"

namespace vklabel::render {

struct ShadedItem {
  uint32_t mesh = 0;
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  uint16_t instance_id = 0;  // 0 for background geometry (table, room)
};

struct ShadedFrame {
  ImageRgb8 rgb;
  ImageGray8 albedo;  // albedo luminance 0..255 (dark surfaces lose depth in the noise model)
  ImageF32 depth;     // camera z, metres, 0 = nothing
  ImageU16 ids;       // instance id of the visible surface
};

class ShadedRenderer {
 public:
  ShadedRenderer(const gpu::Context& ctx, const Intrinsics& K, float near_m = 0.05f);
  ~ShadedRenderer();
  ShadedRenderer(const ShadedRenderer&) = delete;
  ShadedRenderer& operator=(const ShadedRenderer&) = delete;

  uint32_t addMesh(const Mesh& mesh);
  // light_world: direction towards the light in the world frame.
  ShadedFrame render(const Eigen::Isometry3d& T_world_camera, const std::vector<ShadedItem>& items,
                     const Eigen::Vector3d& light_world = Eigen::Vector3d(0.3, -0.4, 1.0).normalized());
  const Intrinsics& intrinsics() const { return K_; }

 private:
  struct Impl;
  const gpu::Context& ctx_;
  Intrinsics K_;
  float near_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vklabel::render
