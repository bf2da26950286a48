// The fusion kernels (Fuser::run) against their CPU references
// (core/fusion/reference/fusion_reference.h). Each kernel is fed the GPU's own inputs (the
// previous kernel's GPU output), so a difference points at one kernel; tolerances cover float
// rounding (GPU vs CPU float, half-float and snorm16 quantisation), never different rules.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "tests/fusion/parity_rig.h"

namespace vklabel {
namespace {

using namespace parity_test;

// ---- fusion ----

// Checks every kernel of one Fuser::run against its reference, each on the GPU's inputs:
// association (claims, new flags) on the map before, update on the GPU's claims, append on the
// GPU's flags, cleanup + gather on the GPU's map before cleanup; and the stats against a
// CPU-only fusion step. Returns the GPU's stats.
fusion::FusionStats fuseAndCompare(Rig& rig, const Frame& f, const Eigen::Isometry3d& T, uint32_t time) {
  rig.prepare(f, T, time);
  const std::vector<Surfel> before = download(rig.surfels.map(), rig.surfels.count);
  const std::vector<uint32_t> index = rig.index.index_map.download();
  const fusion::FuseView view = rig.fuseView(T, time);
  const fusion::FusionStats stats = rig.fuser.run(rig.frame, T, time, rig.index, rig.surfels);
  const uint32_t n_before_cleanup = rig.surfels.count + stats.removed;
  const std::vector<Surfel> after_append = download(rig.surfels.spare(), n_before_cleanup);
  const std::vector<Surfel> after = download(rig.surfels.map(), rig.surfels.count);

  // fuse_associate.comp
  const fusion::Association assoc = fusion::fuseAssociateReference(before, index, view);
  const std::vector<uint32_t> claims = rig.fuser.claims().download(before.size());
  const std::vector<uint32_t> new_flags = rig.fuser.newFlags().download();
  EXPECT_LE(countDifferent(claims, assoc.claims), 2 + before.size() / 2000) << "claims";
  EXPECT_LE(countDifferent(new_flags, assoc.new_flags), 2 + new_flags.size() / 2000) << "new-surfel flags";

  // fuse_update.comp on the GPU's claims.
  std::vector<Surfel> cpu = before;
  fusion::fuseUpdateReference(cpu, claims, view);
  EXPECT_SURFELS_NEAR(std::vector<Surfel>(after_append.begin(), after_append.begin() + long(before.size())), cpu);

  // fuse_append.comp on the GPU's flags (over the GPU's updated map, so only appends differ).
  cpu.assign(after_append.begin(), after_append.begin() + long(before.size()));
  const uint32_t added = fusion::fuseAppendReference(cpu, new_flags, view);
  EXPECT_EQ(stats.added, added);
  EXPECT_SURFELS_NEAR(after_append, cpu);

  // fuse_cleanup.comp + surfel_gather.comp on the GPU's map before cleanup.
  const std::vector<uint32_t> keep = fusion::fuseCleanupReference(after_append, view);
  EXPECT_EQ(stats.removed, uint32_t(std::count(keep.begin(), keep.end(), 0u)));
  const std::vector<Surfel> kept = fusion::surfelGatherReference(after_append, keep);
  EXPECT_EQ(after.size(), kept.size());
  EXPECT_TRUE(after.size() == kept.size() && std::memcmp(after.data(), kept.data(), after.size() * sizeof(Surfel)) == 0)
      << "the gather copies surfels unchanged, in order";

  // The pixels' surfels (fuse_associate's choices, fuse_append's new surfels) on the GPU's
  // new-surfel flags, and surfel_gather.comp's remap.
  const uint32_t first_new = uint32_t(before.size());
  fusion::Association on_gpu_flags = assoc;
  on_gpu_flags.new_flags = new_flags;
  const std::vector<uint32_t> pixel_surfels = rig.fuser.pixelSurfels().download();
  EXPECT_LE(countDifferent(pixel_surfels, fusion::pixelSurfelsReference(on_gpu_flags, first_new, stats.added)),
            2 + new_flags.size() / 2000)
      << "pixel surfels";
  const std::vector<uint32_t> remap = rig.fuser.surfelRemap().download(n_before_cleanup);
  EXPECT_EQ(countDifferent(remap, fusion::surfelRemapReference(keep)), 0u) << "remap";

  // predict_refresh.comp on the GPU's splat keys, pixel surfels and remap, then the gather.
  constexpr float kMinConf = 0.5f;  // new surfels near the image centre pass, those further out not
  rig.refresh(first_new, kMinConf);
  std::vector<uint32_t> keys;
  for (uint64_t k : rig.index.splat_key.download()) keys.push_back(uint32_t(k));
  const std::vector<uint32_t> ids =
      fusion::predictRefreshReference(after, keys, pixel_surfels, remap, first_new, kMinConf);
  EXPECT_EQ(countDifferent(rig.prediction.index_map.download(), ids), 0u) << "refreshed prediction";
  const fusion::PredictedMaps maps = fusion::predictGatherReference(after, ids, predictView(rig.config, T, time, kMinConf));
  const auto vertex = rig.prediction.vertex[0].download(), normal = rig.prediction.normal[0].download();
  size_t vertex_differs = 0, normal_differs = 0;
  for (size_t i = 0; i < vertex.size(); ++i) {
    vertex_differs += (vertex[i] - maps.vertex[i]).norm() > 1e-5f * (1.0f + std::abs(maps.vertex[i].z()));
    normal_differs += (normal[i] - maps.normal[i]).norm() > 1e-6f;
  }
  EXPECT_LE(vertex_differs, vertex.size() / 1000) << "refreshed prediction: vertices";
  EXPECT_EQ(normal_differs, 0u) << "refreshed prediction: normals";
  EXPECT_EQ(countDifferent(rig.prediction.color.download(), maps.color), 0u) << "refreshed prediction: colours";

  // The whole step on the CPU alone.
  std::vector<Surfel> cpu_map = before;
  const fusion::FusionStats cpu_stats = fusion::fuseReference(cpu_map, index, view);
  EXPECT_NEAR(double(cpu_stats.added), double(stats.added), 2 + 1e-3 * stats.added);
  EXPECT_NEAR(double(cpu_stats.removed), double(stats.removed), 2 + 1e-3 * stats.removed);
  EXPECT_EQ(cpu_stats.map_full, stats.map_full);
  return stats;
}

TEST_F(KernelParityTest, FusionKernelsMatchWithEdgeCases) {
  Scene scene(ctx());
  FusionConfig config;
  config.capacity = 60000;
  Rig rig(ctx(), config);
  const uint32_t t0 = 300;  // late enough for surfels last updated at frame 50 to be "old"

  // Empty map: every valid pixel becomes a surfel, in pixel order.
  const fusion::FusionStats s0 = fuseAndCompare(rig, scene.frame(Eigen::Isometry3d::Identity(), 0),
                                                Eigen::Isometry3d::Identity(), t0);
  const fusion::FuseView v0 = rig.fuseView(Eigen::Isometry3d::Identity(), t0);
  uint32_t measured = 0;  // pixels with a vertex and a normal (depth edges have no normal)
  for (size_t i = 0; i < v0.raw_vertex.size(); ++i) measured += v0.raw_vertex[i].w() > 0 && v0.normal[i].w() > 0;
  EXPECT_GT(measured, rig.frame.valid_pixels * 9 / 10);
  EXPECT_EQ(s0.added, measured);
  EXPECT_EQ(s0.removed, 0u);

  // Hand-built surfels next to the fused ones, in world = first camera coordinates (the far
  // wall is the plane z = 2 m, facing the camera; the box and sphere are nearer). Their
  // creation frames are unique in the map, so they can be found after fusion.
  const Eigen::Isometry3d T1 = pose(0.04, 0.01, 0.02, 3.0);
  const Eigen::Vector3f out_of_view(3.0f, 0.0f, 1.0f);
  const Eigen::Vector3f facing(0, 0, -1);
  auto tilted = [](double deg) {  // about the x axis, away from facing the camera
    return Eigen::Vector3f(0.0f, float(std::sin(deg * M_PI / 180)), -float(std::cos(deg * M_PI / 180)));
  };
  auto onWall = [&](int u, int v, float in_front_m) {
    const Eigen::Vector3f p = v0.raw_vertex[size_t(v) * camera().width + size_t(u)].head<3>();
    return Eigen::Vector3f(p * (1.0f - in_front_m / p.z()));
  };
  for (const auto& [u, v] : {std::pair{45, 95}, std::pair{60, 95}, std::pair{70, 95}})
    ASSERT_NEAR(onWall(u, v, 0.0f).z(), 2.0f, 1e-3f) << "pixel (" << u << ", " << v << ") sees the far wall";
  struct Probe {
    const char* what;
    Eigen::Vector3f position, normal;
    float conf, radius;
    uint32_t init_time, last_seen;
    bool kept, updated;
  };
  const Probe probes[] = {
      {"unstable, old, out of view", out_of_view, facing, 3.0f, 0.004f, 50, 50, false, false},
      {"stable, old, out of view", out_of_view + Eigen::Vector3f(0, 0.2f, 0), facing, 20.0f, 0.004f, 51, 51, true,
       false},
      {"unstable, created long ago, updated at t0", out_of_view + Eigen::Vector3f(0, 0.6f, 0), facing, 3.0f, 0.004f, 52,
       t0, true, false},
      {"unstable, young, out of view", out_of_view + Eigen::Vector3f(0, 0.4f, 0), facing, 3.0f, 0.004f, t0 - 1, t0, true,
       false},
      {"unstable floater in front of the wall (free space)", Eigen::Vector3f(-0.25f, 0.25f, 1.0f), facing, 3.0f, 0.004f,
       t0 - 2, t0, false, false},
      {"stable floater in front of the wall", Eigen::Vector3f(-0.15f, 0.25f, 1.0f), facing, 20.0f, 0.004f, t0 - 3, t0, true,
       false},
      // Beyond the 5 cm free-space margin (and the association window).
      {"unstable, 7 cm in front of the wall (free space)", onWall(45, 95, 0.07f), facing, 3.0f, 0.004f, t0 - 4, t0, false,
       false},
      // 3 cm in front: nearer than the splat depth tolerance (1 %), within the association window.
      {"stable, normal 43 degrees off the wall's", onWall(60, 95, 0.03f), tilted(43), 20.0f, 0.02f, t0 - 5, t0, true, true},
      {"stable, normal 47 degrees off the wall's", onWall(70, 95, 0.03f), tilted(47), 20.0f, 0.02f, t0 - 6, t0, true, false},
  };
  std::vector<Surfel> map = download(rig.surfels.map(), rig.surfels.count);
  for (const Probe& p : probes) {
    SurfelValues s;
    s.position = p.position;
    s.normal = p.normal;
    s.confidence = p.conf;
    s.radius = p.radius;
    s.color = 0xff00ffu;
    s.init_time = p.init_time;
    s.last_seen = p.last_seen;
    map.push_back(fusion::encodeSurfel(s));
  }
  upload(rig.surfels, map);

  const fusion::FusionStats s1 = fuseAndCompare(rig, scene.frame(T1, 1), T1, t0 + 1);
  EXPECT_GT(s1.added, 100u) << "the moved camera sees new surfaces";
  EXPECT_GE(s1.removed, 3u);
  std::vector<SurfelValues> after;
  for (const Surfel& s : download(rig.surfels.map(), rig.surfels.count)) after.push_back(fusion::decodeSurfel(s));
  for (const Probe& p : probes) {
    const auto it = std::find_if(after.begin(), after.end(), [&](const SurfelValues& s) { return s.init_time == p.init_time; });
    EXPECT_EQ(it != after.end(), p.kept) << p.what;
    if (it != after.end()) {
      EXPECT_EQ(it->last_seen, p.updated ? t0 + 1 : p.last_seen) << p.what << (p.updated ? ": not fused" : ": fused");
    }
  }
  // Most of the map was seen again and confirmed.
  size_t updated = 0;
  for (const auto& s : after) updated += s.last_seen == t0 + 1 && s.init_time == t0;
  EXPECT_GT(updated, size_t(s0.added) / 2);
}

TEST_F(KernelParityTest, FullMapAppendsUpToCapacityInPixelOrder) {
  Scene scene(ctx());
  FusionConfig config;
  config.capacity = 5000;  // less than one frame's pixels
  Rig rig(ctx(), config);
  const fusion::FusionStats s0 =
      fuseAndCompare(rig, scene.frame(Eigen::Isometry3d::Identity(), 0), Eigen::Isometry3d::Identity(), 0);
  EXPECT_TRUE(s0.map_full);
  EXPECT_EQ(s0.added, config.capacity);
  EXPECT_EQ(rig.surfels.count, config.capacity);
  // Full already: the next frame updates and adds nothing.
  const Eigen::Isometry3d T1 = pose(0.02, 0, 0, 1.0);
  const fusion::FusionStats s1 = fuseAndCompare(rig, scene.frame(T1, 1), T1, 1);
  EXPECT_TRUE(s1.map_full);
  EXPECT_EQ(s1.added, 0u);
}

TEST_F(KernelParityTest, FrameWithoutDepthOnAnEmptyMapAddsNothing) {
  FusionConfig config;
  config.capacity = 1000;
  Rig rig(ctx(), config);
  Frame blank;
  blank.intrinsics = camera();
  blank.depth = ImageF32(camera().width, camera().height, 0.0f);
  const fusion::FusionStats s = fuseAndCompare(rig, blank, Eigen::Isometry3d::Identity(), 0);
  EXPECT_EQ(s.added, 0u);
  EXPECT_EQ(s.removed, 0u);
  EXPECT_FALSE(s.map_full);
  EXPECT_EQ(rig.surfels.count, 0u);
}

}  // namespace
}  // namespace vklabel
