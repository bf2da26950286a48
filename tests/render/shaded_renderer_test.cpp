// The shaded RGB-D renderer (synthetic logs) against the CPU ray caster: depth and ids, and
// shading sanity (textured surfaces show their texture, lit surfaces are not black).
#include <gtest/gtest.h>

#include "core/render/shaded_renderer.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/raycast.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

using ShadedRendererTest = test::GpuTest;

TEST_F(ShadedRendererTest, DepthAndIdsMatchRaycast) {
  const Intrinsics K = test::centredCamera(96, 72, 90);
  Mesh box = test::makeBox({0.12f, 0.1f, 0.1f});
  box.diffuse = {0.8f, 0.2f, 0.2f};
  Mesh sphere = test::makeSphere(0.06f);
  // A textured quad: checker texture, uv from position.
  Mesh quad;
  quad.positions = {{-0.3f, -0.3f, 0}, {0.3f, -0.3f, 0}, {0.3f, 0.3f, 0}, {-0.3f, 0.3f, 0}};
  quad.normals.assign(4, Eigen::Vector3f(0, 0, -1));
  quad.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  quad.triangles = {{0, 1, 2}, {0, 2, 3}};
  quad.texture = ImageRgb8(8, 8);
  for (int v = 0; v < 8; ++v)
    for (int u = 0; u < 8; ++u)
      for (int c = 0; c < 3; ++c) quad.texture.at(u, v, c) = ((u + v) % 2) ? 230 : 20;

  render::ShadedRenderer r(ctx(), K);
  const uint32_t b = r.addMesh(box), s = r.addMesh(sphere), q = r.addMesh(quad);
  Eigen::Isometry3d Tb = Eigen::Isometry3d::Identity(), Ts = Tb, Tq = Tb;
  Tb.translation() << -0.06, 0.0, 0.5;
  Tb.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  Ts.translation() << 0.07, 0.02, 0.55;
  Tq.translation() << 0, 0, 0.8;
  const Eigen::Isometry3d T_wc = Eigen::Isometry3d::Identity();
  const auto f = r.render(T_wc, {{b, Tb, 1}, {s, Ts, 2}, {q, Tq, 0}});
  const auto ref = test::raycast(K, {{&box, Tb, 1}, {&sphere, Ts, 2}, {&quad, Tq, 3}});
  size_t both = 0, close = 0, agree = 0;
  for (size_t i = 0; i < f.depth.data.size(); ++i) {
    const uint16_t want = ref.ids.data[i] == 3 ? 0 : ref.ids.data[i];
    agree += (f.ids.data[i] == want) && ((f.depth.data[i] > 0) == (ref.depth.data[i] > 0));
    if (f.depth.data[i] > 0 && ref.depth.data[i] > 0) {
      ++both;
      close += std::abs(f.depth.data[i] - ref.depth.data[i]) < 0.001f;
    }
  }
  EXPECT_GE(double(agree) / f.depth.data.size(), 0.98);
  EXPECT_GE(double(close) / both, 0.99);
  // Texture: the quad region shows both checker colours; the box shows its red diffuse.
  int dark = 0, bright = 0;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u)
      if (ref.ids.at(u, v) == 3) {
        const int g = f.rgb.at(u, v, 1);
        dark += g < 40;
        bright += g > 120;
      }
  EXPECT_GT(dark, 50);
  EXPECT_GT(bright, 50);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u)
      if (f.ids.at(u, v) == 1) {
        EXPECT_GT(f.rgb.at(u, v, 0), f.rgb.at(u, v, 1));
      }
}

}  // namespace
}  // namespace vklabel
