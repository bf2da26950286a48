#pragma once
// What the stage tests (kernel parity, tracking) share: a textured room with a box and a sphere
// (slanted, curved and occluding surfaces) rendered as RGB-D frames, and the stages that build
// a map on one surfel store.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/fusion/fuse.h"
#include "core/fusion/fusion_config.h"
#include "core/fusion/maps.h"
#include "core/fusion/predict.h"
#include "core/fusion/preprocess.h"
#include "core/render/shaded_renderer.h"
#include "core/synth/synth.h"
#include "core/types/frame.h"
#include "core/types/intrinsics.h"

namespace vklabel::test {

struct RoomLayout {
  Eigen::Vector3f size;  // the room's inside, metres; the camera at the origin looks along +z
  int texture_px = 64;   // synth::tileTexture(texture_px, texture_seed) on every wall
  uint32_t texture_seed = 1;
  float texture_repeat_m = 0.5f;
  double box_z = 1.6, sphere_z = 1.4;  // depth of the box's and the sphere's centres, metres
  bool wall_only = false;              // the room alone, without the box and the sphere
};

// The tracking tests' room: large, with a fine 2-D texture (stripes would leave an aperture
// problem), the camera 2 m from the far wall, the box and the sphere in front of it.
inline RoomLayout trackingRoom(bool wall_only = false) {
  return {.size = {8.0f, 6.0f, 4.0f},
          .texture_px = 256,
          .texture_seed = 3,
          .texture_repeat_m = 1.0f,
          .box_z = 1.4,
          .sphere_z = 1.2,
          .wall_only = wall_only};
}

struct RoomScene {
  Mesh room, box = synth::makeBox({0.3f, 0.2f, 0.25f}), sphere = synth::makeSphere(0.15f, 24, 48);
  Intrinsics K;
  render::ShadedRenderer renderer;
  std::vector<render::ShadedItem> items;

  RoomScene(const gpu::Context& ctx, const Intrinsics& camera, const RoomLayout& layout)
      : room(synth::makeTexturedBox(layout.size, synth::tileTexture(layout.texture_px, layout.texture_seed),
                                    layout.texture_repeat_m, true)),
        K(camera),
        renderer(ctx, camera) {
    items = {{renderer.addMesh(room), Eigen::Isometry3d::Identity(), 0}};
    if (layout.wall_only) return;
    Eigen::Isometry3d Tb = Eigen::Isometry3d::Identity(), Ts = Tb;
    Tb.translation() << 0.3, 0.2, layout.box_z;
    Tb.linear() = Eigen::AngleAxisd(0.6, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
    Ts.translation() << -0.35, -0.1, layout.sphere_z;
    items.push_back({renderer.addMesh(box), Tb, 1});
    items.push_back({renderer.addMesh(sphere), Ts, 2});
  }
  Frame frame(const Eigen::Isometry3d& T_world_camera, int index) {
    const auto f = renderer.render(T_world_camera, items);
    Frame out;
    out.index = index;
    out.depth = f.depth;
    out.color = f.rgb;
    out.intrinsics = K;
    return out;
  }
};

// The stages up to fusion on one surfel store of `capacity` surfels, for frames of K.
struct FusionStages {
  fusion::FusionConfig config;
  fusion::SurfelStore surfels;
  fusion::Preprocessor preprocessor;
  fusion::ModelPredictor predictor;
  fusion::Fuser fuser;

  FusionStages(const gpu::Context& ctx, const fusion::FusionConfig& c, const Intrinsics& K, uint32_t capacity)
      : config(c), surfels(ctx, capacity), preprocessor(ctx, c), predictor(ctx, c, K), fuser(ctx, c, K) {}
};

}  // namespace vklabel::test
