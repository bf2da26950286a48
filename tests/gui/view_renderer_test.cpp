// The GUI's offscreen view renderer and replay parser, headless (lavapipe, validation on).
// The splat kernel against a CPU reference (the nearest surfel whose disc covers the pixel).
// Invariants: a pick on a splatted plane returns a point on the plane on the pixel's ray; a
// pick on a mesh returns the ray-traced point (CPU ray caster); transparent meshes are
// click-through; markers do not change the pick target.
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "core/mesh/geometry.h"
#include "gui/replay.h"
#include "gui/view_renderer.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/raycast.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

using ViewTest = test::GpuTest;

// The ray through pixel (u, v) of the camera, in world coordinates, at camera depth z.
Eigen::Vector3d onRay(const gui::ViewCamera& c, int u, int v, double z) {
  return c.T_world_camera * Eigen::Vector3d((u - c.K.cx) / c.K.fx * z, (v - c.K.cy) / c.K.fy * z, z);
}

// view_splat.comp: every pixel shows the nearest surfel among those whose projected disc covers it
// (integer offsets (du, dv) from the pixel nearest the projected centre with du^2 + dv^2 <= r^2,
// r = radius f / z clamped to kMaxSplatRadiusPx; the centre pixel always). Each surfel's colour is
// its id. Pixels where float rounding could decide otherwise (a centre half-way between pixels,
// an offset on the disc's rim, two depths within 1e-5) are not compared.
TEST_F(ViewTest, SplatShowsTheNearestCoveringSurfelAsTheCpuReference) {
  const int W = 96, H = 72;
  const gui::ViewCamera cam{gui::viewIntrinsics(W, H), Eigen::Isometry3d::Identity()};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  struct Ref {
    double u, v, r, z;
  };
  std::vector<gui::layout::ViewSurfel> surfels;
  std::vector<Ref> ref;
  for (uint32_t id = 0; id < 400; ++id) {
    const double z = 0.5 + uni(rng), u = -4 + (W + 8) * uni(rng), v = -4 + (H + 8) * uni(rng);
    const double r_px = 0.3 + 7.5 * uni(rng) * uni(rng);  // mostly small; some above the clamp
    const Eigen::Vector3f p(float((u - cam.K.cx) * z / cam.K.fx), float((v - cam.K.cy) * z / cam.K.fy), float(z));
    const Eigen::Vector3f rgb = Eigen::Vector3f(float(id & 255), float(id >> 8), 0.0f) / 255.0f;
    surfels.push_back(gui::makeSurfel(p, {0, 0, -1}, rgb, float(r_px * z / cam.K.fx)));
    // From the stored floats, as the shader sees them.
    const gui::layout::ViewSurfel& s = surfels.back();
    ref.push_back({cam.K.fx * s.px / s.pz + cam.K.cx, cam.K.fy * s.py / s.pz + cam.K.cy,
                   std::min(double(s.radius) * cam.K.fx / s.pz, double(gui::kMaxSplatRadiusPx)), double(s.pz)});
  }
  gui::SceneGpu scene(ctx());
  scene.setSurfels(surfels);
  gui::ViewRenderer view(ctx(), W, H);
  gui::ViewContent content;
  content.background = {1, 1, 1};  // id 0xffff: no surfel
  view.render(scene, cam, content);
  const ImageRgb8 img = view.readColor();

  // Per pixel: the nearest sure cover, and whether a doubtful one (or a near tie) could win.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> sure_z(W * H, kInf), doubt_z(W * H, kInf);
  std::vector<int> sure_id(W * H, -1);
  for (size_t id = 0; id < ref.size(); ++id) {
    const Ref& s = ref[id];
    const bool centre_doubt = std::abs(std::abs(s.u - std::floor(s.u)) - 0.5) < 1e-3 ||
                              std::abs(std::abs(s.v - std::floor(s.v)) - 0.5) < 1e-3;
    const int cu = int(std::lround(s.u)), cv = int(std::lround(s.v)), ri = int(std::ceil(s.r)) + 1;
    for (int dv = -ri; dv <= ri; ++dv)
      for (int du = -ri; du <= ri; ++du) {
        const int x = cu + du, y = cv + dv;
        if (x < 0 || y < 0 || x >= W || y >= H) continue;
        const double d2 = du * du + dv * dv, r2 = s.r * s.r;
        const bool inside = d2 <= r2 || (du == 0 && dv == 0);
        const bool rim = std::abs(d2 - r2) < 1e-3 * std::max(1.0, r2);
        const size_t px = size_t(y) * W + size_t(x);
        if ((centre_doubt && d2 <= (s.r + 1.5) * (s.r + 1.5)) || (rim && !(du == 0 && dv == 0))) {
          doubt_z[px] = std::min(doubt_z[px], s.z);
        } else if (inside) {
          if (std::abs(s.z - sure_z[px]) < 1e-5) doubt_z[px] = std::min(doubt_z[px], s.z);
          if (s.z < sure_z[px]) sure_z[px] = s.z, sure_id[px] = int(id);
        }
      }
  }
  int compared = 0, covered = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t px = size_t(y) * W + size_t(x);
      if (doubt_z[px] < kInf && doubt_z[px] <= sure_z[px] + 1e-5) continue;
      const int gpu_id = img.at(x, y, 0) | img.at(x, y, 1) << 8;
      EXPECT_EQ(gpu_id, sure_id[px] < 0 ? 0xffff : sure_id[px]) << "pixel " << x << "," << y;
      ++compared;
      covered += sure_id[px] >= 0;
    }
  std::printf("splat vs CPU reference: %d of %d pixels compared, %d covered\n", compared, W * H, covered);
  EXPECT_GT(compared, W * H * 9 / 10);
  EXPECT_GT(covered, compared / 2);
  EXPECT_LT(covered, compared);  // some background left between the discs
}

TEST_F(ViewTest, PickOnSplattedPlaneLiesOnThePlaneAndTheRay) {
  const int W = 160, H = 120;
  gui::SceneGpu scene(ctx());
  // A plane at z = 0.6 m facing the camera, filling the view: surfels 2 mm apart, 1.5 mm radius.
  std::vector<gui::layout::ViewSurfel> surfels;
  for (int i = -250; i <= 250; ++i)
    for (int j = -200; j <= 200; ++j)
      surfels.push_back(gui::makeSurfel({0.002f * i, 0.002f * j, 0.6f}, {0, 0, -1}, {0.2f, 0.6f, 0.9f}, 0.0015f));
  scene.setSurfels(surfels);
  gui::ViewRenderer view(ctx(), W, H);
  const gui::ViewCamera cam{gui::viewIntrinsics(W, H), Eigen::Isometry3d::Identity()};
  view.render(scene, cam, {});
  const ImageRgb8 img = view.readColor();
  for (auto [u, v] : {std::pair{80, 60}, {10, 10}, {150, 100}, {33, 97}}) {
    const gui::Pick p = view.pick(u, v);
    ASSERT_TRUE(p.hit) << u << "," << v;
    EXPECT_EQ(p.mesh, -1);
    EXPECT_NEAR(p.point.z(), 0.6, 1e-4);
    // The pixel holds one surfel whose disc may miss the pixel's ray; then the surfel's centre:
    // within half a pixel diagonal of the ray at this distance.
    EXPECT_LT((p.point - onRay(cam, u, v, 0.6)).norm(), 0.71 * 0.6 / cam.K.fx) << u << "," << v;
    EXPECT_NEAR(img.at(u, v, 2), 0.9 * 255, 2);  // the surfel colour
  }
  // Outside the view: no hit.
  EXPECT_FALSE(view.pick(-1, 5).hit);
}

// The three colour modes on a plane of surfels facing the camera whose confidence grows from 0
// to 50 left to right (stable from 10): RGB is the surfel colour, normals are 0.5 n + 0.5, and
// confidence follows gui::confidenceColor, with the jump from blue to yellow at the threshold.
TEST_F(ViewTest, ColourModesShowColourNormalAndConfidence) {
  const int W = 160, H = 120;
  gui::SceneGpu scene(ctx());
  std::vector<gui::layout::ViewSurfel> surfels;
  const auto confidence = [](double x) { return float(50.0 * (x + 0.5)); };  // x in [-0.5, 0.5]
  for (int i = -250; i <= 250; ++i)
    for (int j = -200; j <= 200; ++j)
      surfels.push_back(gui::makeSurfel({0.002f * i, 0.002f * j, 0.6f}, {0, 0, -1}, {0.2f, 0.6f, 0.9f}, 0.0015f,
                                        confidence(0.002 * i)));
  scene.setSurfels(surfels);
  gui::ViewRenderer view(ctx(), W, H);
  const gui::ViewCamera cam{gui::viewIntrinsics(W, H), Eigen::Isometry3d::Identity()};
  gui::ViewContent content;
  content.stable_confidence = 10.0f;
  const auto expectPixel = [&](const ImageRgb8& img, int u, int v, const Eigen::Vector3f& rgb, const char* what) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(img.at(u, v, c), rgb[c] * 255, 2.5) << what << " at " << u << "," << v;
  };
  content.mode = gui::ColorMode::Color;
  view.render(scene, cam, content);
  expectPixel(view.readColor(), 80, 60, {0.2f, 0.6f, 0.9f}, "rgb");
  content.mode = gui::ColorMode::Normals;
  view.render(scene, cam, content);
  expectPixel(view.readColor(), 80, 60, {0.5f, 0.5f, 0.0f}, "normals");
  content.mode = gui::ColorMode::Confidence;
  view.render(scene, cam, content);
  const ImageRgb8 img = view.readColor();
  int below = 0, above = 0;
  for (int u = 2; u < W - 2; u += 3) {
    const gui::Pick p = view.pick(u, 60);
    ASSERT_TRUE(p.hit);
    // The pixel's surfel is within a surfel spacing (2 mm, 0.1 of confidence) of the pick point.
    const float c = confidence(p.point.x());
    if (std::abs(c - content.stable_confidence) < 0.2f) continue;
    expectPixel(img, u, 60, gui::confidenceColor(c, content.stable_confidence), "confidence");
    (c < content.stable_confidence ? below : above)++;
  }
  EXPECT_GT(below, 3);
  EXPECT_GT(above, 3);
  // The threshold is a visible step: light blue just below, yellow just above.
  EXPECT_GT(gui::confidenceColor(9.9f, 10.0f).z(), 0.9f);
  EXPECT_LT(gui::confidenceColor(10.0f, 10.0f).z(), 0.3f);
  EXPECT_GT(gui::confidenceColor(10.0f, 10.0f).x(), 0.9f);
}

TEST_F(ViewTest, PickOnMeshMatchesTheRayCasterAndTransparencyIsClickThrough) {
  const int W = 128, H = 96;
  gui::SceneGpu scene(ctx());
  Mesh box = test::makeBox({0.2f, 0.15f, 0.1f});
  mesh::computeVertexNormals(box);
  const uint32_t id = scene.addMesh(box);
  Eigen::Isometry3d T_world_box = Eigen::Isometry3d::Identity();
  T_world_box.linear() = Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  T_world_box.translation() << 0.02, -0.01, 0.8;
  gui::ViewRenderer view(ctx(), W, H);
  const gui::ViewCamera cam{gui::viewIntrinsics(W, H), Eigen::Isometry3d::Identity()};
  gui::ViewContent content;
  content.meshes.push_back({id, T_world_box, {0.8f, 0.3f, 0.3f, 1.0f}});
  content.markers.push_back({{T_world_box.translation()}, {1, 1, 0}, 5});
  view.render(scene, cam, content);
  const test::RaycastResult truth = test::raycast(cam.K, {{&box, T_world_box, 1}});
  int checked = 0;
  for (int v = 5; v < H - 5; v += 3)
    for (int u = 5; u < W - 5; u += 3) {
      const gui::Pick p = view.pick(u, v);
      const float z = truth.depth.at(u, v);
      // Silhouette pixels may go either way.
      if (z == 0.0f || truth.depth.at(u - 1, v) == 0.0f || truth.depth.at(u + 1, v) == 0.0f) continue;
      ASSERT_TRUE(p.hit) << u << "," << v;
      EXPECT_EQ(p.mesh, 0);
      EXPECT_LT((p.point - onRay(cam, u, v, z)).norm(), 5e-4) << u << "," << v;
      ++checked;
    }
  EXPECT_GT(checked, 10);
  // The marker covers the box centre's pixel in colour but not in the pick target.
  Eigen::Vector2d c;
  ASSERT_TRUE(cam.project(T_world_box.translation(), &c));
  const ImageRgb8 img = view.readColor();
  EXPECT_GT(img.at(int(std::lround(c.x())), int(std::lround(c.y())), 1), 200);  // yellow
  EXPECT_TRUE(view.pick(int(std::lround(c.x())), int(std::lround(c.y()))).hit);
  // Semi-transparent: drawn, but clicks go through to what is behind (nothing here).
  content.meshes[0].rgba[3] = 0.5f;
  content.markers.clear();
  view.render(scene, cam, content);
  EXPECT_FALSE(view.pick(int(std::lround(c.x())), int(std::lround(c.y()))).hit);
  EXPECT_GT(view.readColor().at(int(std::lround(c.x())), int(std::lround(c.y())), 0), 60);
}

TEST(Replay, ParsesEventsAndNamesBadLines) {
  const auto dir = test::freshOutputDir("gui-replay-parse");
  const std::string good = (dir / "good.txt").string(), bad = (dir / "bad.txt").string();
  std::ofstream(good) << "size 1024 768\n# comment\nclick 10 20\nkey Enter  # accept\ncamera frame 3\n"
                         "drag 1 2 3 4 middle\nwait 2\nscreenshot a\ncolors confidence\npress 5.5 6\nmove 7 8.25\n"
                         "release 7 8.25\nquit\n";
  const gui::ReplayScript s = gui::readReplay(good);
  EXPECT_EQ(s.width, 1024);
  EXPECT_EQ(s.height, 768);
  ASSERT_EQ(s.events.size(), 11u);
  EXPECT_EQ(s.events[0].kind, "click");
  EXPECT_EQ(s.events[0].numbers, (std::vector<double>{10, 20}));
  EXPECT_EQ(s.events[1].text, "Enter");
  EXPECT_EQ(s.events[1].source, "key Enter");  // as the windows log it: comment and spaces dropped
  EXPECT_EQ(s.events[4].source, "wait 2");
  EXPECT_EQ(s.events[2].numbers, (std::vector<double>{3}));
  EXPECT_EQ(s.events[3].text, "middle");
  EXPECT_EQ(s.events[3].line, 6);
  EXPECT_EQ(s.events[6].text, "confidence");
  EXPECT_EQ(s.events[7].kind, "press");
  EXPECT_EQ(s.events[8].numbers, (std::vector<double>{7, 8.25}));
  for (const char* text : {"jump 1 2\n", "click 10\n", "key\n", "click 1 2 3\n", "click 1 2\nsize 800 600\n",
                           "drag 1 2 3 4 left\n", "colors purple\n", "press 1\n"}) {
    std::ofstream(bad) << text;
    try {
      gui::readReplay(bad);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(bad + ":"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace vklabel
