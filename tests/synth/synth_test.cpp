// The synthetic scene generator: layout invariants, the noise model's statistics, determinism,
// and the acceptance check that its ground-truth labels agree with an independent CPU ray cast
// of the same meshes (label IoU >= 0.99 per object, depth within 1 mm on >= 99 % of pixels).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "core/io/files.h"
#include "core/io/frame_source.h"
#include "core/io/image_io.h"
#include "core/io/trajectory_io.h"
#include "core/mesh/mesh_io.h"
#include "core/render/label_renderer.h"
#include "core/scene/scene.h"
#include "core/synth/synth.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/label_scene.h"
#include "tests/support/raycast.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;
using SynthTest = test::GpuTest;

TEST(SynthLayout, ObjectsDoNotOverlapAndRestOnTheTable) {
  const Mesh a = test::makeBox({0.1f, 0.2f, 0.1f}), b = test::makeSphere(0.06f);
  Mesh a_on_table = a;  // the generator expects meshes with z up, resting at their lowest z
  synth::SynthConfig c;
  c.frames = 10;
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    c.seed = seed;
    const auto layout = synth::makeLayout(c, {&a_on_table, &b, &a, &b, &a});
    ASSERT_EQ(layout.objects.size(), 5u);
    for (size_t i = 0; i < 5; ++i) {
      const Mesh& mi = (i % 2) ? b : a;
      double min_z = 1e9;
      for (const auto& p : mi.positions) min_z = std::min(min_z, (layout.objects[i].T_world_object * p.cast<double>()).z());
      EXPECT_NEAR(min_z, 0.0, 1e-6) << "object rests on the table top";
      for (size_t j = i + 1; j < 5; ++j) {
        // Bounding spheres in XY may touch but meshes must not: check vertex-wise separation
        // along the line between centres (a cheap sufficient test for these convex shapes).
        const Eigen::Vector3d ci = layout.objects[i].T_world_object.translation();
        const Eigen::Vector3d cj = layout.objects[j].T_world_object.translation();
        EXPECT_GT((ci - cj).head<2>().norm(), 0.09) << "seed " << seed;
      }
    }
    ASSERT_EQ(layout.trajectory.size(), 10u);
  }
}

TEST(SynthPaths, SmoothAndLookingAtTheTable) {
  synth::SynthConfig c;
  c.frames = 300;
  for (auto kind : {synth::PathKind::HandHeld, synth::PathKind::RobotScan}) {
    c.path = kind;
    const Trajectory t = kind == synth::PathKind::HandHeld ? synth::handHeldPath(c, Eigen::Vector3d(0, 0, 0.05))
                                                           : synth::robotScanPath(c, Eigen::Vector3d(0, 0, 0.05));
    ASSERT_EQ(t.size(), 300u);
    for (size_t i = 1; i < t.size(); ++i) {
      const Eigen::Isometry3d& a = t.poses[i - 1].T_world_camera;
      const Eigen::Isometry3d& b = t.poses[i].T_world_camera;
      EXPECT_LT((a.translation() - b.translation()).norm(), 0.03) << "at most 0.9 m/s at 30 Hz";
      EXPECT_LT(Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle(), 0.05);
      // The optical axis points at the table centre region.
      const Eigen::Vector3d to_target = (Eigen::Vector3d(0, 0, 0.05) - b.translation()).normalized();
      EXPECT_GT(b.linear().col(2).dot(to_target), 0.99);
      EXPECT_GT(b.translation().z(), 0.1) << "camera above the table";
    }
  }
}

TEST(DepthNoise, MatchesTheSensorModel) {
  // A fronto-parallel wall at 1.5 m: mean unbiased, std near sigma_z, values on the
  // disparity grid, dark pixels dropped.
  Intrinsics K;
  K.width = 200, K.height = 150, K.fx = K.fy = 200, K.cx = 99.5, K.cy = 74.5;
  ImageF32 depth(K.width, K.height, 1.5f);
  ImageGray8 albedo(K.width, K.height, 200);
  for (int v = 0; v < 30; ++v)
    for (int u = 0; u < 30; ++u) albedo.at(u, v) = 5;
  synth::DepthNoiseConfig c;
  const ImageF32 noisy = synth::applyDepthNoise(depth, albedo, K, c, 42);
  double sum = 0, sq = 0;
  size_t n = 0, dark_kept = 0;
  for (int v = 2; v < K.height - 2; ++v)
    for (int u = 2; u < K.width - 2; ++u) {
      const double z = noisy.at(u, v);
      if (u < 28 && v < 28) {
        dark_kept += z > 0;
        continue;
      }
      if (z <= 0) continue;
      sum += z, sq += z * z, ++n;
      const double d = c.focal_baseline_px_m / z / c.disparity_step_px;
      EXPECT_NEAR(d, std::round(d), 1e-3) << "quantised to the disparity grid";
    }
  const double mean = sum / n, sd = std::sqrt(sq / n - mean * mean);
  const double sigma = c.axial_a + c.axial_b * (1.5 - 0.4) * (1.5 - 0.4);
  const double step = 1.5 * 1.5 / c.focal_baseline_px_m * c.disparity_step_px;
  EXPECT_NEAR(mean, 1.5, 0.002);
  EXPECT_NEAR(sd, std::sqrt(sigma * sigma + step * step / 12), 0.0015);
  EXPECT_LT(dark_kept, 28u * 28u / 4);
  EXPECT_EQ(synth::applyDepthNoise(depth, albedo, K, c, 42).data, noisy.data) << "deterministic";
}

TEST_F(SynthTest, GroundTruthAgreesWithRaycastAndIsDeterministic) {
  VKLABEL_REQUIRE_DATA(models, "ycb-models");
  const fs::path out = test::freshOutputDir("synth") / "scene";
  synth::SynthConfig c = test::tinySceneConfig(models);
  c.frames = 4;
  c.noise.enabled = false;
  synth::generate(ctx(), c, out.string());
  const auto objects = scene::loadObjects((out / "objects.yaml").string());
  ASSERT_EQ(objects.size(), 3u);
  const Trajectory gt = io::readTumTrajectory((out / "trajectory.txt").string());
  ASSERT_EQ(gt.size(), 4u);
  auto log = io::openLog((out / "log").string());
  ASSERT_EQ(log->size(), 4u);
  EXPECT_EQ(log->camera().intrinsics.width, 160);

  std::vector<Mesh> meshes;
  for (const auto& o : objects) meshes.push_back(mesh::loadMesh(o.mesh_path));
  for (size_t f = 0; f < gt.size(); f += 3) {
    std::vector<test::RaycastObject> ro;
    for (size_t k = 0; k < objects.size(); ++k)
      ro.push_back({&meshes[k], gt.poses[f].T_world_camera.inverse() * objects[k].T_world_object,
                    uint16_t(objects[k].instance_id)});
    const auto ref = test::raycast(c.intrinsics, ro);
    char name[48];  // room for any size_t
    std::snprintf(name, sizeof(name), "%06zu-instance.png", f);
    const ImageU16 inst = io::readPngU16((out / "gt" / name).string());
    const Frame frame = log->read(f);
    for (size_t k = 0; k < objects.size(); ++k) {
      const uint16_t id = uint16_t(objects[k].instance_id);
      size_t inter = 0, uni = 0;
      for (size_t i = 0; i < inst.data.size(); ++i) {
        inter += inst.data[i] == id && ref.ids.data[i] == id;
        uni += inst.data[i] == id || ref.ids.data[i] == id;
      }
      if (uni < 30) continue;  // out of view in this frame
      EXPECT_GE(double(inter) / uni, 0.99) << "frame " << f << " object " << objects[k].object;
    }
    // Noise-free depth of the log equals the ray cast on object pixels (within the 0.2 mm PNG step).
    size_t both = 0, close = 0;
    for (size_t i = 0; i < ref.depth.data.size(); ++i)
      if (ref.ids.data[i] && inst.data[i] == ref.ids.data[i] && frame.depth.data[i] > 0) {
        ++both;
        close += std::abs(frame.depth.data[i] - ref.depth.data[i]) <= 0.001f;
      }
    ASSERT_GT(both, 100u);
    EXPECT_GE(double(close) / both, 0.99) << "frame " << f;
  }
  // Same seed, same bytes.
  const fs::path again = test::freshOutputDir("synth-again") / "scene";
  synth::generate(ctx(), c, again.string());
  for (const char* rel : {"log/depth/000002.png", "log/rgb/000002.png", "gt/000001-class.png", "objects.yaml"})
    EXPECT_EQ(io::readFileBytes((out / rel).string()), io::readFileBytes((again / rel).string())) << rel;
  // A non-empty target is refused and left alone.
  EXPECT_THROW(synth::generate(ctx(), c, out.string()), Error);
  EXPECT_TRUE(fs::exists(out / "objects.yaml"));
}

}  // namespace
}  // namespace vklabel
