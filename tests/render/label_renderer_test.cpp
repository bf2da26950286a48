// The label rasteriser against an independent CPU ray caster (tests/support/raycast.*):
// labels IoU >= 0.99 per object, depth within 1 mm on >= 99 % of pixels, BOP visibility against
// sensor depth, counts and boxes on the enlarged canvas.
#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <thread>

#include "core/mesh/geometry.h"
#include "core/render/label_renderer.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/raycast.h"

namespace vklabel {
namespace {

using LabelRendererTest = test::GpuTest;

Eigen::Isometry3d pose(double x, double y, double z, double rx = 0, double ry = 0, double rz = 0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() << x, y, z;
  return T;
}

Intrinsics camera() {
  Intrinsics K;
  K.width = 160;
  K.height = 120;
  K.fx = 150;
  K.fy = 152;
  K.cx = 79.3;
  K.cy = 60.1;
  return K;
}

struct Scene {
  Mesh box = test::makeBox({0.10f, 0.15f, 0.08f});
  Mesh sphere = test::makeSphere(0.05f);
  Mesh slab = test::makeBox({0.30f, 0.20f, 0.02f});
  Eigen::Isometry3d T_world_camera = pose(0.02, -0.01, 0.0, 0.05, -0.1, 0.02);
  std::vector<render::RenderItem> items;
  std::vector<const Mesh*> meshes{&box, &sphere, &slab};

  Scene() {
    items.push_back({0, T_world_camera * pose(-0.08, 0.0, 0.6, 0.3, 0.4, 0.1), 3, 1});
    items.push_back({1, T_world_camera * pose(0.05, 0.02, 0.5), 7, 2});
    items.push_back({2, T_world_camera * pose(0.0, 0.03, 0.8, 0.2, 0.0, 0.0), 3, 3});  // behind, occluded
  }
  test::RaycastResult reference(const Intrinsics& K, int mx = 0, int my = 0) const {
    std::vector<test::RaycastObject> objs;
    for (const auto& it : items)
      objs.push_back({meshes[it.mesh], T_world_camera.inverse() * it.T_world_object, it.instance_id});
    return test::raycast(K, objs, mx, my);
  }
};

double iou(const ImageGray8& a, const ImageU16& ids, uint16_t id) {
  size_t inter = 0, uni = 0;
  for (size_t i = 0; i < a.data.size(); ++i) {
    const bool x = a.data[i] != 0, y = ids.data[i] == id;
    inter += x && y;
    uni += x || y;
  }
  return uni ? double(inter) / double(uni) : 1.0;
}

TEST_F(LabelRendererTest, MatchesRaycastReference) {
  Scene s;
  const Intrinsics K = camera();
  render::LabelRenderer r(ctx(), {.intrinsics = K});
  for (const Mesh* m : s.meshes) r.addMesh(*m);
  const LabelFrame f = r.renderOne(s.T_world_camera, s.items);
  const test::RaycastResult ref = s.reference(K);

  ASSERT_EQ(f.objects.size(), 3u);
  for (const auto& o : f.objects) {
    EXPECT_GT(o.px_count_visib, 50u) << "object " << o.instance_id << " should be visible";
    EXPECT_GE(iou(o.mask_visib, ref.ids, o.instance_id), 0.99) << "visible mask of instance " << o.instance_id;
  }
  // Amodal masks against the per-object ray cast (the occluded slab included).
  for (size_t k = 0; k < f.objects.size(); ++k) {
    size_t inter = 0, uni = 0;
    for (size_t i = 0; i < ref.object_depth[k].data.size(); ++i) {
      const bool x = f.objects[k].mask.data[i] != 0, y = ref.object_depth[k].data[i] > 0;
      inter += x && y;
      uni += x || y;
    }
    EXPECT_GE(double(inter) / double(uni), 0.99) << "amodal mask " << k;
    EXPECT_EQ(f.objects[k].px_count_image, size_t(std::count(f.objects[k].mask.data.begin(), f.objects[k].mask.data.end(), 1)));
  }
  EXPECT_LT(f.objects[2].px_count_visib, f.objects[2].px_count_all) << "the slab is partly occluded";
  // Class and instance images agree with each other and the reference.
  size_t both = 0, close = 0, label_agree = 0;
  for (size_t i = 0; i < ref.depth.data.size(); ++i) {
    label_agree += f.instance_ids.data[i] == ref.ids.data[i];
    if (f.instance_ids.data[i] != 0) {
      const uint16_t cls = f.class_ids.data[i];
      EXPECT_EQ(cls, f.instance_ids.data[i] == 2 ? 7 : 3);
    }
    if (ref.depth.data[i] > 0 && f.depth.data[i] > 0) {
      ++both;
      close += std::abs(ref.depth.data[i] - f.depth.data[i]) <= 0.001f;
    }
  }
  EXPECT_GE(double(label_agree) / double(ref.depth.data.size()), 0.99);
  EXPECT_GE(double(close) / double(both), 0.99) << "depth within 1 mm";
  // Pose output: T_camera_object = T_world_camera^-1 T_world_object.
  EXPECT_TRUE(f.objects[1].T_camera_object.isApprox(pose(0.05, 0.02, 0.5), 1e-9));
}

TEST_F(LabelRendererTest, SensorDepthExcludesUnmodelledOccluders) {
  Scene s;
  const Intrinsics K = camera();
  render::LabelRenderer r(ctx(), {.intrinsics = K});
  for (const Mesh* m : s.meshes) r.addMesh(*m);
  const test::RaycastResult ref = s.reference(K);
  // The sensor sees the modelled scene, plus a "hand" at 0.3 m over a block, plus a hole.
  ImageF32 sensor(K.width, K.height, 2.0f);
  for (size_t i = 0; i < sensor.data.size(); ++i)
    if (ref.depth.data[i] > 0) sensor.data[i] = ref.depth.data[i] + 0.002f;
  for (int v = 40; v < 80; ++v)
    for (int u = 30; u < 60; ++u) sensor.at(u, v) = 0.3f;
  for (int v = 50; v < 70; ++v)
    for (int u = 90; u < 110; ++u) sensor.at(u, v) = 0.0f;  // no measurement: visible (BOP)
  const LabelFrame f = r.renderOne(s.T_world_camera, s.items, &sensor);
  for (size_t k = 0; k < f.objects.size(); ++k) {
    const auto& o = f.objects[k];
    uint32_t visib = 0, valid = 0, all = 0;
    for (size_t i = 0; i < sensor.data.size(); ++i) {
      const float d = ref.object_depth[k].data[i];
      if (d <= 0) continue;
      ++all;
      valid += sensor.data[i] > 0;
      visib += (d - sensor.data[i] <= 0.015f) || sensor.data[i] <= 0;
    }
    // Rasteriser and ray caster may differ on a few silhouette pixels.
    EXPECT_NEAR(double(o.px_count_image), all, 0.01 * all + 2) << k;
    EXPECT_NEAR(double(o.px_count_valid), valid, 0.01 * all + 2) << k;
    EXPECT_NEAR(double(o.px_count_visib), visib, 0.01 * all + 2) << k;
  }
  for (int v = 40; v < 80; ++v)
    for (int u = 30; u < 60; ++u) EXPECT_EQ(f.class_ids.at(u, v), 0) << "hand pixel " << u << "," << v;
}

TEST_F(LabelRendererTest, TruncatedObjectCountsOnEnlargedCanvas) {
  const Intrinsics K = camera();
  Mesh box = test::makeBox({0.2f, 0.2f, 0.2f});
  const Eigen::Isometry3d T_wc = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d T_wo = pose(-0.55, 0.05, 1.0, 0.3, 0.5, 0.0);  // straddles the left edge
  render::LabelRenderer r(ctx(), {.intrinsics = K});
  r.addMesh(box);
  const auto f = r.renderOne(T_wc, {{0, T_wo, 1, 1}});
  const auto ref = test::raycast(K, {{&box, T_wo, 1}}, K.width, K.height);
  uint32_t all = 0, inside = 0;
  int minx = 1 << 30, maxx = -(1 << 30), miny = 1 << 30, maxy = -(1 << 30);
  for (int v = 0; v < ref.ids.height; ++v)
    for (int u = 0; u < ref.ids.width; ++u)
      if (ref.ids.at(u, v)) {
        ++all;
        const int x = u - K.width, y = v - K.height;
        inside += x >= 0 && y >= 0 && x < K.width && y < K.height;
        minx = std::min(minx, x), maxx = std::max(maxx, x), miny = std::min(miny, y), maxy = std::max(maxy, y);
      }
  const auto& o = f.objects[0];
  ASSERT_GT(all, inside);
  EXPECT_NEAR(double(o.px_count_all), all, 0.01 * all);
  EXPECT_NEAR(double(o.px_count_image), inside, 0.01 * inside + 2);
  EXPECT_NEAR(o.visib_fract, double(inside) / all, 0.01);
  EXPECT_LT(o.bbox_obj[0], 0) << "amodal box extends past the left edge";
  EXPECT_NEAR(o.bbox_obj[0], minx, 1);
  EXPECT_NEAR(o.bbox_obj[1], miny, 1);
  EXPECT_NEAR(o.bbox_obj[2], maxx - minx, 2);
  EXPECT_NEAR(o.bbox_obj[3], maxy - miny, 2);
  EXPECT_EQ(o.bbox_visib[0], 0) << "visible box is clipped to the image";
}

TEST_F(LabelRendererTest, BatchesGiveTheSameResultAsSingleFrames) {
  Scene s;
  const Intrinsics K = camera();
  render::LabelRenderer single(ctx(), {.intrinsics = K});
  render::LabelRenderer batched(ctx(), {.intrinsics = K, .batch = 3});
  for (const Mesh* m : s.meshes) single.addMesh(*m), batched.addMesh(*m);
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 5; ++i) poses.push_back(s.T_world_camera * pose(0.01 * i, 0, -0.02 * i, 0, 0.02 * i, 0));
  const auto a = single.render(poses, s.items);
  const auto b = batched.render(poses, s.items);
  ASSERT_EQ(a.size(), 5u);
  ASSERT_EQ(b.size(), 5u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].instance_ids.data, b[i].instance_ids.data) << i;
    EXPECT_EQ(a[i].depth.data, b[i].depth.data) << i;
    for (size_t k = 0; k < a[i].objects.size(); ++k) EXPECT_EQ(a[i].objects[k].px_count_all, b[i].objects[k].px_count_all);
  }
}

// The GPU stages are timed one after another (timestamps between them): none is negative, the
// total is their sum, and the full mode's draw, finish and readback take time (the labels + depth
// mode copies inside its draw stage).
TEST_F(LabelRendererTest, GpuStagesAreTimedOneAfterAnother) {
  using R = render::LabelRenderer;
  Scene s;
  const Intrinsics K = camera();
  R full(ctx(), {.intrinsics = K, .batch = 2});
  R fast(ctx(),
         {.intrinsics = K, .batch = 2, .mode = render::LabelMode::LabelsDepth, .raster = render::LabelRaster::Graphics});
  for (const Mesh* m : s.meshes) full.addMesh(*m), fast.addMesh(*m);
  const std::vector<Eigen::Isometry3d> poses(3, s.T_world_camera);
  const ImageF32 sensor(K.width, K.height, 2.0f);
  full.render(poses, s.items, {&sensor, &sensor, &sensor});
  fast.render(poses, s.items);
  const auto& a = full.lastGpuStagesMs();
  const auto& b = fast.lastGpuStagesMs();
  if (a[R::kDraw] == 0.0) GTEST_SKIP() << "no timestamp queries on this device";
  double sum = 0.0;
  for (size_t i = 0; i < R::kStages; ++i) {
    EXPECT_GE(a[i], 0.0) << "stage " << i;
    EXPECT_GE(b[i], 0.0) << "stage " << i;
    sum += a[i];
  }
  EXPECT_DOUBLE_EQ(full.lastGpuMs(), sum);
  for (const size_t stage : {R::kDraw, R::kFinish, R::kReadback}) EXPECT_GT(a[stage], 0.0) << "stage " << stage;
  EXPECT_GT(b[R::kDraw], 0.0);
}

// The full mode without reading the depth back (what `vklabel render` uses): the same labels,
// statistics and masks, and no depth image.
TEST_F(LabelRendererTest, FullModeWithoutDepthReadbackKeepsEverythingElse) {
  Scene s;
  const Intrinsics K = camera();
  render::LabelRenderer with(ctx(), {.intrinsics = K, .batch = 2});
  render::LabelRenderer without(ctx(), {.intrinsics = K, .batch = 2, .read_depth = false});
  for (const Mesh* m : s.meshes) with.addMesh(*m), without.addMesh(*m);
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 3; ++i) poses.push_back(s.T_world_camera * pose(0.01 * i, 0, -0.02 * i, 0, 0.02 * i, 0));
  const ImageF32 sensor(K.width, K.height, 0.7f);
  const auto a = with.render(poses, s.items, {&sensor, &sensor, &sensor});
  const auto b = without.render(poses, s.items, {&sensor, &sensor, &sensor});
  ASSERT_EQ(b.size(), 3u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].depth.width, K.width);
    EXPECT_TRUE(b[i].depth.data.empty()) << i;
    EXPECT_EQ(a[i].instance_ids.data, b[i].instance_ids.data) << i;
    EXPECT_EQ(a[i].class_ids.data, b[i].class_ids.data) << i;
    ASSERT_EQ(a[i].objects.size(), b[i].objects.size());
    size_t visible = 0;
    for (size_t k = 0; k < a[i].objects.size(); ++k) {
      const ObjectLabel &x = a[i].objects[k], &y = b[i].objects[k];
      EXPECT_EQ(x.px_count_all, y.px_count_all);
      EXPECT_EQ(x.px_count_valid, y.px_count_valid);
      EXPECT_EQ(x.px_count_visib, y.px_count_visib);
      EXPECT_EQ(x.bbox_visib, y.bbox_visib);
      EXPECT_EQ(x.mask.data, y.mask.data);
      EXPECT_EQ(x.mask_visib.data, y.mask_visib.data);
      visible += x.px_count_visib;
    }
    EXPECT_GT(visible, 100u) << "frame " << i << ": the sensor plane hides nothing";
  }
}

// Back faces of closed meshes are culled (LabelRendererConfig::cull_closed_meshes): labels,
// depth and per-object statistics stay those of two-sided drawing, in both modes. A box with
// one face missing, seen through the hole, keeps its inside (drawn two-sided).
TEST_F(LabelRendererTest, CullingClosedMeshesChangesNothing) {
  Scene s;
  ASSERT_TRUE(mesh::isClosedAndOutward(s.box));
  ASSERT_TRUE(mesh::isClosedAndOutward(s.sphere));
  Mesh open = s.slab;
  open.triangles.resize(open.triangles.size() - 2);
  ASSERT_FALSE(mesh::isClosedAndOutward(open));
  s.meshes[2] = &open;
  const Intrinsics K = camera();
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 3; ++i) poses.push_back(s.T_world_camera * pose(0.01 * i, 0, -0.02 * i, 0, 0.3 * i, 0));
  using render::LabelMode, render::LabelRaster;
  for (const auto& [mode, raster] : {std::pair{LabelMode::Full, LabelRaster::Graphics},
                                     std::pair{LabelMode::LabelsDepth, LabelRaster::Graphics},
                                     std::pair{LabelMode::LabelsDepth, LabelRaster::Compute}}) {
    render::LabelRenderer culled(ctx(), {.intrinsics = K, .batch = 3, .mode = mode, .raster = raster});
    render::LabelRenderer two_sided(
        ctx(), {.intrinsics = K, .batch = 3, .mode = mode, .raster = raster, .cull_closed_meshes = false});
    for (const Mesh* m : s.meshes) culled.addMesh(*m), two_sided.addMesh(*m);
    const auto a = culled.render(poses, s.items);
    const auto b = two_sided.render(poses, s.items);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].instance_ids.data, b[i].instance_ids.data) << i;
      size_t depth_differs = 0;
      for (size_t p = 0; p < a[i].depth.data.size(); ++p) depth_differs += std::abs(a[i].depth.data[p] - b[i].depth.data[p]) > 1e-6f;
      EXPECT_EQ(depth_differs, 0u) << i;
      ASSERT_EQ(a[i].objects.size(), b[i].objects.size());
      for (size_t k = 0; k < a[i].objects.size(); ++k) {
        EXPECT_EQ(a[i].objects[k].px_count_all, b[i].objects[k].px_count_all) << i << " " << k;
        EXPECT_EQ(a[i].objects[k].px_count_visib, b[i].objects[k].px_count_visib) << i << " " << k;
        EXPECT_EQ(a[i].objects[k].mask_visib.data, b[i].objects[k].mask_visib.data) << i << " " << k;
        EXPECT_EQ(a[i].objects[k].mask.data, b[i].objects[k].mask.data) << i << " " << k;
      }
    }
  }
}

// The labels + depth mode (depth-tested attachments, or the compute rasteriser) gives the full
// mode's labels and depth without sensor depth, batched, and no per-object data.
TEST_F(LabelRendererTest, LabelsDepthModeMatchesTheFullMode) {
  for (const auto raster : {render::LabelRaster::Graphics, render::LabelRaster::Compute}) {
  SCOPED_TRACE(raster == render::LabelRaster::Graphics ? "graphics" : "compute");
  Scene s;
  const Intrinsics K = camera();
  render::LabelRenderer full(ctx(), {.intrinsics = K});
  render::LabelRenderer fast(ctx(), {.intrinsics = K, .batch = 2, .mode = render::LabelMode::LabelsDepth, .raster = raster});
  for (const Mesh* m : s.meshes) full.addMesh(*m), fast.addMesh(*m);
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 3; ++i) poses.push_back(s.T_world_camera * pose(0.01 * i, 0, -0.02 * i, 0, 0.02 * i, 0));
  const auto a = full.render(poses, s.items);
  const auto b = fast.render(poses, s.items);
  ASSERT_EQ(b.size(), 3u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(b[i].objects.empty());
    size_t labelled = 0, differ = 0;
    for (size_t p = 0; p < a[i].instance_ids.data.size(); ++p) {
      labelled += a[i].instance_ids.data[p] != 0;
      // Same rasterisation rule; where two objects' surfaces nearly meet, the depth test on NDC
      // depth (D32) may pick the other one than the metric-depth atomicMin does.
      differ += a[i].instance_ids.data[p] != b[i].instance_ids.data[p] || a[i].class_ids.data[p] != b[i].class_ids.data[p] ||
                std::abs(a[i].depth.data[p] - b[i].depth.data[p]) > 1e-6f;
    }
    EXPECT_GT(labelled, 1000u) << i;
    EXPECT_LE(differ, labelled / 200) << "frame " << i << ": " << differ << " of " << labelled << " pixels differ";
  }
  }
}

// The compute rasteriser (LabelRaster::Compute, the default on CPU devices) against the graphics
// path and the CPU ray caster, in views that exercise its host-side cluster culling and clipping:
// objects cut by the image border, one wholly outside, a two-sided open mesh seen from behind,
// over batches of 3 (so the last is short) in one reused slot; then the open mesh tilted through the near plane
// (its part in front is drawn, nothing nearer than near_m). Same pixel-centre rule: only centres within rounding of
// an edge may differ.
TEST_F(LabelRendererTest, ComputeRasteriserMatchesGraphicsAndRaycast) {
  const Intrinsics K = camera();
  Mesh box = test::makeBox({0.10f, 0.15f, 0.08f});
  Mesh sphere = test::makeSphere(0.05f);
  Mesh open = test::makeBox({0.30f, 0.20f, 0.02f});
  open.triangles.resize(open.triangles.size() - 2);
  const std::vector<const Mesh*> meshes{&box, &sphere, &open};
  const std::vector<render::RenderItem> items{
      {0, pose(-0.24, 0.0, 0.6, 0.3, 0.4, 0.1), 3, 1},    // cut by the left border
      {1, pose(0.04, 0.02, 0.5), 7, 2},                   // inside
      {2, pose(0.0, 0.03, 0.8, 3.0, 0.0, 0.0), 3, 3},     // open mesh, turned around
      {1, pose(2.0, 0.0, 0.5), 7, 4},                     // outside the view
  };
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 4; ++i) poses.push_back(pose(0.01 * i, 0.005 * i, 0.0, 0.0, 0.02 * i, 0.0));
  render::LabelRenderer graphics(ctx(), {.intrinsics = K, .batch = 4, .mode = render::LabelMode::LabelsDepth,
                                         .raster = render::LabelRaster::Graphics});
  // One slot: every batch reuses the memory the last one drew into (only its drawn rows are cleared).
  render::LabelRenderer compute(ctx(), {.intrinsics = K, .batch = 3, .in_flight = 1,
                                        .mode = render::LabelMode::LabelsDepth, .raster = render::LabelRaster::Compute});
  for (const Mesh* m : meshes) graphics.addMesh(*m), compute.addMesh(*m);
  auto countDiffering = [](const LabelFrame& a, const LabelFrame& b) {
    size_t differ = 0;
    for (size_t p = 0; p < a.instance_ids.data.size(); ++p)
      differ += a.instance_ids.data[p] != b.instance_ids.data[p] || a.class_ids.data[p] != b.class_ids.data[p] ||
                std::abs(a.depth.data[p] - b.depth.data[p]) > 1e-5f * std::max(1.0f, a.depth.data[p]);
    return differ;
  };
  auto idIou = [](const ImageU16& a, const ImageU16& b, uint16_t id) {
    size_t inter = 0, uni = 0;
    for (size_t i = 0; i < a.data.size(); ++i) inter += a.data[i] == id && b.data[i] == id, uni += a.data[i] == id || b.data[i] == id;
    return uni ? double(inter) / double(uni) : 1.0;
  };
  const auto a = graphics.render(poses, items, {}, false);
  const auto b = compute.render(poses, items, {}, false);
  ASSERT_EQ(b.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    std::vector<test::RaycastObject> objs;
    for (const auto& it : items) objs.push_back({meshes[it.mesh], poses[i].inverse() * it.T_world_object, it.instance_id});
    const test::RaycastResult ref = test::raycast(K, objs);
    size_t labelled = 0, both = 0, close = 0;
    std::set<uint16_t> seen;
    for (size_t p = 0; p < a[i].instance_ids.data.size(); ++p) {
      const uint16_t id = b[i].instance_ids.data[p];
      labelled += a[i].instance_ids.data[p] != 0;
      seen.insert(id);
      EXPECT_EQ(id == 0, b[i].depth.data[p] == 0.0f) << p;
      if (ref.depth.data[p] > 0 && b[i].depth.data[p] > 0) {
        ++both;
        close += std::abs(ref.depth.data[p] - b[i].depth.data[p]) <= 0.001f;
      }
    }
    EXPECT_GT(labelled, 1000u) << i;
    const size_t differ = countDiffering(a[i], b[i]);
    EXPECT_LE(differ, labelled / 200) << "frame " << i << ": " << differ << " of " << labelled << " pixels differ";
    for (uint16_t id : {1, 2, 3}) {
      EXPECT_TRUE(seen.count(id)) << "frame " << i << ": object " << id << " not drawn";
      EXPECT_GE(idIou(ref.ids, b[i].instance_ids, id), 0.99) << "frame " << i << " object " << id;
    }
    EXPECT_FALSE(seen.count(4)) << "object outside the view drawn";
    EXPECT_GE(double(close) / double(both), 0.99) << "depth within 1 mm, frame " << i;
  }

  const std::vector<render::RenderItem> cut{{2, pose(0.0, 0.06, 0.06, 0.6, 0.0, 0.0), 5, 5}};  // 5 mm from the camera
  const auto c = graphics.render(poses, cut, {}, false);
  const auto d = compute.render(poses, cut, {}, false);
  float nearest = 1e9f;
  for (size_t i = 0; i < poses.size(); ++i) {
    size_t labelled = 0;
    for (size_t p = 0; p < d[i].depth.data.size(); ++p) {
      labelled += c[i].instance_ids.data[p] != 0;
      if (!d[i].instance_ids.data[p]) continue;
      nearest = std::min(nearest, d[i].depth.data[p]);
      EXPECT_GE(d[i].depth.data[p], 0.01f) << "nearer than the near plane, pixel " << p;
    }
    EXPECT_GT(labelled, 1000u) << i;
    const size_t differ = countDiffering(c[i], d[i]);
    EXPECT_LE(differ, labelled / 200) << "near plane, frame " << i << ": " << differ << " of " << labelled << " differ";
  }
  EXPECT_LT(nearest, 0.012f) << "the mesh should reach the near plane in view";
}

// The full mode's batch shrinks to keep its per-object texel views within the device's limit.
TEST(LabelRendererBatch, FullModeBatchKeepsTexelViewsWithinTheLimit) {
  EXPECT_EQ(render::detail::fullModeBatch(64, 6, 640 * 480, size_t(1) << 27), 64u);    // 72 would fit
  EXPECT_EQ(render::detail::fullModeBatch(256, 6, 640 * 480, size_t(1) << 27), 72u);   // 256 would not
  EXPECT_EQ(render::detail::fullModeBatch(8, 0, 640 * 480, 1000), 8u);                 // nothing drawn
  EXPECT_EQ(render::detail::fullModeBatch(8, 2, 500, 1000), 1u);                       // exactly one frame
  EXPECT_THROW(render::detail::fullModeBatch(8, 3, 500, 1000), Error);                 // not even one
}

// renderStream hands out batches in frame order; consumers on other threads keep them while the
// next ones render, so with more batches than in_flight slots the stream must wait for their
// release and reuse the memory. The frames equal render()'s, one frame per submission.
TEST_F(LabelRendererTest, StreamedBatchesMatchRenderAndRecycleTheirMemory) {
  Scene s;
  const Intrinsics K = camera();
  render::LabelRenderer single(ctx(), {.intrinsics = K, .in_flight = 1});
  render::LabelRenderer streamed(ctx(), {.intrinsics = K, .batch = 2, .in_flight = 2});
  for (const Mesh* m : s.meshes) single.addMesh(*m), streamed.addMesh(*m);
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 7; ++i) poses.push_back(s.T_world_camera * pose(0.01 * i, 0, -0.02 * i, 0, 0.02 * i, 0));
  const auto expected = single.render(poses, s.items);

  std::vector<LabelFrame> got(poses.size());
  std::vector<size_t> firsts;
  std::vector<std::thread> readers;
  streamed.renderStream(poses, s.items, {}, true, [&](std::shared_ptr<const render::LabelBatch> batch) {
    firsts.push_back(batch->first());
    readers.emplace_back([&got, batch] {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));  // still held when the next batch wants a slot
      for (uint32_t f = 0; f < batch->size(); ++f) {
        const render::LabelView v = batch->view(f);
        got[batch->first() + f] = batch->frame(f);
        const LabelFrame& lf = got[batch->first() + f];
        for (size_t p = 0; p < lf.instance_ids.data.size(); ++p)
          ASSERT_EQ(v.id(p), uint32_t(lf.class_ids.data[p]) | uint32_t(lf.instance_ids.data[p]) << 16);
      }
    });
  });
  for (auto& t : readers) t.join();
  EXPECT_EQ(firsts, (std::vector<size_t>{0, 2, 4, 6}));
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(got[i].instance_ids.data, expected[i].instance_ids.data) << i;
    EXPECT_EQ(got[i].depth.data, expected[i].depth.data) << i;
    ASSERT_EQ(got[i].objects.size(), expected[i].objects.size());
    for (size_t k = 0; k < got[i].objects.size(); ++k) {
      EXPECT_EQ(got[i].objects[k].px_count_visib, expected[i].objects[k].px_count_visib) << i;
      EXPECT_EQ(got[i].objects[k].mask_visib.data, expected[i].objects[k].mask_visib.data) << i;
    }
  }

  // A consumer's exception ends the stream; the renderer stays usable.
  EXPECT_THROW(streamed.renderStream(poses, s.items, {}, false,
                                     [](std::shared_ptr<const render::LabelBatch>) { throw Error("consumer failed"); }),
               Error);
  const auto again = streamed.render(poses, s.items);
  EXPECT_EQ(again.back().instance_ids.data, expected.back().instance_ids.data);
}

// The packed masks the exporters read (LabelBatch::maskWords, no images) are bit for bit the mask
// images of LabelBatch::frame, and frame(f, false) has the same statistics without the images.
TEST_F(LabelRendererTest, PackedMasksAreTheMaskImagesBits) {
  Scene s;
  const Intrinsics K = camera();
  render::LabelRenderer r(ctx(), {.intrinsics = K, .batch = 3, .in_flight = 1});
  for (const Mesh* m : s.meshes) r.addMesh(*m);
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 3; ++i) poses.push_back(s.T_world_camera * pose(0.02 * i, 0.01, -0.02 * i, 0, 0.03 * i, 0));
  size_t set_bits = 0;
  r.renderStream(poses, s.items, {}, true, [&](std::shared_ptr<const render::LabelBatch> batch) {
    const uint32_t wpr = batch->maskWordsPerRow();
    ASSERT_EQ(wpr, uint32_t((K.width + 31) / 32));
    for (uint32_t f = 0; f < batch->size(); ++f) {
      const LabelFrame full = batch->frame(f), bare = batch->frame(f, false);
      const uint32_t* words = batch->maskWords(f);
      ASSERT_NE(words, nullptr);
      ASSERT_EQ(bare.objects.size(), full.objects.size());
      for (size_t k = 0; k < full.objects.size(); ++k) {
        EXPECT_TRUE(bare.objects[k].mask.data.empty() && bare.objects[k].mask_visib.data.empty());
        EXPECT_EQ(bare.objects[k].px_count_all, full.objects[k].px_count_all);
        EXPECT_EQ(bare.objects[k].bbox_visib, full.objects[k].bbox_visib);
        for (int plane = 0; plane < 2; ++plane) {
          const ImageGray8& image = plane ? full.objects[k].mask_visib : full.objects[k].mask;
          const uint32_t* bits = words + (2 * k + size_t(plane)) * wpr * size_t(K.height);
          for (int v = 0; v < K.height; ++v)
            for (int u = 0; u < int(wpr * 32); ++u) {
              const bool bit = bits[size_t(v) * wpr + size_t(u) / 32] >> (u % 32) & 1u;
              set_bits += bit;
              // Bits past the row's last pixel stay clear (the exporters' boxes rely on it).
              ASSERT_EQ(bit, u < K.width && image.at(u, v) != 0) << "frame " << f << " object " << k << " plane " << plane;
            }
        }
      }
    }
  });
  EXPECT_GT(set_bits, 1000u);
  // Without masks there are no words to read.
  r.renderStream(poses, s.items, {}, false, [&](std::shared_ptr<const render::LabelBatch> batch) {
    EXPECT_EQ(batch->maskWords(0), nullptr);
  });
}

// The labels + depth mode's atlas (several frames per pass, each in its own rows) gives what one
// frame per pass gives, also for a last pass with fewer frames; only subpixel snapping at the
// offset rows may flip a few edge pixels.
TEST_F(LabelRendererTest, LabelsDepthAtlasMatchesOneFramePerPass) {
  Scene s;
  const Intrinsics K = camera();
  render::LabelRenderer one(ctx(), {.intrinsics = K, .mode = render::LabelMode::LabelsDepth,
                                    .raster = render::LabelRaster::Graphics});
  render::LabelRenderer atlas(ctx(), {.intrinsics = K, .batch = 5, .mode = render::LabelMode::LabelsDepth,
                                      .frames_per_pass = 2, .raster = render::LabelRaster::Graphics});
  for (const Mesh* m : s.meshes) one.addMesh(*m), atlas.addMesh(*m);
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 7; ++i) poses.push_back(s.T_world_camera * pose(0.01 * i, -0.005 * i, -0.02 * i, 0, 0.02 * i, 0));
  const auto a = one.render(poses, s.items, {}, false);
  const auto b = atlas.render(poses, s.items, {}, false);
  ASSERT_EQ(b.size(), poses.size());
  for (size_t i = 0; i < a.size(); ++i) {
    size_t labelled = 0, differ = 0;
    for (size_t p = 0; p < a[i].instance_ids.data.size(); ++p) {
      labelled += a[i].instance_ids.data[p] != 0;
      differ += a[i].instance_ids.data[p] != b[i].instance_ids.data[p] ||
                std::abs(a[i].depth.data[p] - b[i].depth.data[p]) > 1e-6f;
    }
    EXPECT_GT(labelled, 1000u) << i;
    EXPECT_LE(differ, labelled / 200) << "frame " << i << ": " << differ << " of " << labelled << " pixels differ";
  }
}

TEST_F(LabelRendererTest, EmptySceneAndBadInput) {
  const Intrinsics K = camera();
  render::LabelRenderer r(ctx(), {.intrinsics = K});
  const auto f = r.renderOne(Eigen::Isometry3d::Identity(), {});
  EXPECT_TRUE(std::all_of(f.class_ids.data.begin(), f.class_ids.data.end(), [](uint16_t x) { return x == 0; }));
  EXPECT_THROW(r.renderOne(Eigen::Isometry3d::Identity(), {{5, Eigen::Isometry3d::Identity(), 1, 1}}), Error);
  EXPECT_THROW(r.addMesh(Mesh{}), Error);
  ImageF32 wrong(10, 10);
  r.addMesh(test::makeBox({0.1f, 0.1f, 0.1f}));
  EXPECT_THROW(r.renderOne(Eigen::Isometry3d::Identity(), {{0, pose(0, 0, 1), 1, 1}}, &wrong), Error);
}

}  // namespace
}  // namespace vklabel
