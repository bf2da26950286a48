// Invariants of the scene mesh: a sphere and a box seen from all round become closed,
// consistently outward-wound surfaces close to the true one, in a volume far smaller than a
// dense grid of their bounds; and the volume reports a full pool instead of failing silently.
#include <gtest/gtest.h>

#include "core/mesh/geometry.h"
#include "core/tsdf/tsdf_engine.h"
#include "core/tsdf/voxel_codec.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"
#include "tests/tsdf/analytic_views.h"

#include <random>

using namespace vklabel;

namespace {

class TsdfSurface : public test::GpuTest {
 protected:
  Mesh meshOf(const test::AnalyticScene& s, const tsdf::TsdfConfig& config, tsdf::VolumeCounts* counts = nullptr) {
    const Intrinsics K = test::centredCamera(96, 72, 90.0);
    tsdf::TsdfEngine engine(ctx(), K, config);
    const auto views = test::viewsAround(0.6, 3, 8);
    for (size_t i = 0; i < views.size(); ++i) engine.integrate(test::renderView(s, K, views[i], int(i)), views[i]);
    if (counts) *counts = engine.volume().counts();
    return engine.extractMesh();
  }
};

void expectNearSurface(const Mesh& m, const test::AnalyticScene& s, double mean_m, double max_m) {
  double sum = 0, worst = 0;
  for (const auto& p : m.positions) {
    const double d = s.distance(p.cast<double>());
    sum += d, worst = std::max(worst, d);
  }
  EXPECT_LT(sum / double(m.positions.size()), mean_m);
  EXPECT_LT(worst, max_m);
}

}  // namespace

TEST_F(TsdfSurface, SphereIsClosedOutwardAndOnTheSurface) {
  const test::AnalyticScene sphere;
  tsdf::VolumeCounts counts;
  const Mesh m = meshOf(sphere, {.voxel_m = 0.01, .min_weight = 1, .max_blocks = 4096}, &counts);
  ASSERT_GT(m.triangles.size(), 1000u);
  EXPECT_TRUE(mesh::isClosedAndOutward(m));
  expectNearSurface(m, sphere, 0.0015, 0.005);  // 0.15 and 0.5 voxels
  EXPECT_EQ(counts.blocks, counts.blocks_wanted);
  EXPECT_EQ(counts.hash_full, 0u);
  for (const auto& c : m.colors) ASSERT_TRUE((c.array() >= 0.0f).all() && (c.array() <= 1.0f).all());
}

TEST_F(TsdfSurface, BoxIsClosedOutwardAndOnTheSurface) {
  test::AnalyticScene box;
  box.sphere = false;
  const Mesh m = meshOf(box, {.voxel_m = 0.008, .min_weight = 1, .max_blocks = 4096});
  ASSERT_GT(m.triangles.size(), 1000u);
  EXPECT_TRUE(mesh::isClosedAndOutward(m));
  // Projective distances are poor beside edges, and marching cubes rounds edges and corners:
  // a coarser bound than on the sphere.
  expectNearSurface(m, box, 0.004, 0.016);  // 0.5 and 2 voxels
}

TEST_F(TsdfSurface, TheVolumeHoldsTheSurfaceBandOnly) {
  tsdf::VolumeCounts counts;
  const Mesh m = meshOf(test::AnalyticScene{}, {.voxel_m = 0.004, .min_weight = 1, .max_blocks = 8192}, &counts);
  ASSERT_FALSE(m.empty());
  // Blocks (3.2 cm) meeting the sphere's bounding cube with the truncation band (+-1.6 cm).
  const double dense = std::pow(std::ceil(2 * (0.15 + 0.016) / 0.032) + 1, 3);
  EXPECT_LT(double(counts.blocks), 0.5 * dense) << counts.blocks << " blocks of " << dense;
}

TEST_F(TsdfSurface, AFullPoolIsReported) {
  tsdf::VolumeCounts counts;
  const Mesh m = meshOf(test::AnalyticScene{}, {.voxel_m = 0.01, .min_weight = 1, .max_blocks = 16}, &counts);
  EXPECT_EQ(counts.blocks, 16u);
  EXPECT_GT(counts.blocks_wanted, 16u);
}

TEST(TsdfConfig, BadValuesNameTheOption) {
  auto message = [](const tsdf::TsdfConfig& c) {
    try {
      tsdf::validate(c);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({.voxel_m = 0}).find("--voxel 0: expected"), std::string::npos);
  EXPECT_NE(message({.voxel_m = 0.01, .truncation_m = 0.001}).find("--truncation"), std::string::npos);
  EXPECT_NE(message({.max_blocks = 0}).find("--max-blocks"), std::string::npos);
  EXPECT_NE(message({.noise_a_m = 0}).find("--depth-noise"), std::string::npos);
  EXPECT_NE(message({.weight_reference_m = -1}).find("--weight-reference-depth"), std::string::npos);
  EXPECT_NE(message({.truncation_sigmas = 20}).find("--truncation-sigmas"), std::string::npos);
  EXPECT_NE(message({.max_sigma_m = 1e-5}).find("--max-sigma"), std::string::npos);
  tsdf::TsdfConfig noise;
  EXPECT_THROW(tsdf::parseDepthNoise("0.001,0.002", &noise), Error);
  tsdf::parseDepthNoise(tsdf::depthNoiseText({.noise_a_m = 0.002, .noise_b_per_m = 0.003, .noise_z0_m = 0.5}), &noise);
  EXPECT_EQ(noise.noise_a_m, 0.002);
  EXPECT_EQ(noise.noise_z0_m, 0.5);
  EXPECT_THROW(tsdf::parseBounds("0,0,0,1,1"), Error);
  EXPECT_THROW(tsdf::parseBounds("0,0,0,1,1,-1"), Error);
  EXPECT_THROW(tsdf::parseBounds("a,0,0,1,1,1"), Error);
  const tsdf::CropBox b = tsdf::parseBounds("-1,-2,-3,1,2,3.5");
  EXPECT_EQ(b.min_m, Eigen::Vector3d(-1, -2, -3));
  EXPECT_EQ(b.max_m, Eigen::Vector3d(1, 2, 3.5));
}

// The 8-byte voxel keeps distance and weight to half a step of their 16 bits, the sign of the
// distance near the surface, and spans the widest truncation a sample can have.
TEST(VoxelCodec, PacksWithinHalfAStepOverTheWholeRange) {
  for (const tsdf::TsdfConfig& c : {tsdf::TsdfConfig{}, tsdf::TsdfConfig{.noise_a_m = 0.01, .truncation_sigmas = 6.0}}) {
    const tsdf::VoxelCodec codec(c);
    const double range = std::max(c.maxTruncation(), c.truncation_sigmas * c.depthSigma(c.sampleDepthLimit())) /
                         c.truncation();
    EXPECT_NEAR(codec.tsdf_per_step * VKL_TSDF_DISTANCE_STEPS, range, 1e-5 * range);
    for (double t = -range; t <= range; t += range / 997.0)
      for (float w : {0.0f, 0.37f, 2.4f, c.max_weight}) {
        const tsdf::VoxelValue v = codec.unpack(codec.pack({float(t), w, 0x12345678u}));
        EXPECT_NEAR(v.tsdf, t, 0.501 * codec.tsdf_per_step);
        EXPECT_NEAR(v.weight, w, 0.501 * codec.weight_per_step);
        EXPECT_EQ(v.color, 0x12345678u);
      }
    EXPECT_LT(codec.unpack(codec.pack({-0.6f * codec.tsdf_per_step, 1.0f, 0u})).tsdf, 0.0f);
    EXPECT_GT(codec.unpack(codec.pack({0.6f * codec.tsdf_per_step, 1.0f, 0u})).tsdf, 0.0f);
    EXPECT_NEAR(codec.unpack(codec.pack({float(-2 * range), 2 * c.max_weight, 0u})).tsdf, -range, 1e-5 * range);
    EXPECT_NEAR(codec.unpack(codec.pack({float(2 * range), 2 * c.max_weight, 0u})).weight, c.max_weight, 1e-4);
  }
  EXPECT_GT(tsdf::VoxelCodec({.noise_a_m = 0.01, .truncation_sigmas = 6.0}).tsdf_per_step,
            tsdf::VoxelCodec({}).tsdf_per_step * 2);
}

TEST_F(TsdfSurface, TheWeightThresholdDropsSurfaceSeenInFewerFrames) {
  const Mesh all = meshOf(test::AnalyticScene{}, {.voxel_m = 0.01, .min_weight = 1, .max_blocks = 4096});
  const Mesh some = meshOf(test::AnalyticScene{}, {.voxel_m = 0.01, .min_weight = 6, .max_blocks = 4096});
  const Mesh none = meshOf(test::AnalyticScene{}, {.voxel_m = 0.01, .max_weight = 128, .min_weight = 100, .max_blocks = 4096});
  EXPECT_LT(some.triangles.size(), all.triangles.size());
  EXPECT_GT(some.triangles.size(), 0u);
  EXPECT_TRUE(none.empty());
}

// Behind-surface weights falling to 0 at the truncation (TsdfConfig::weight_dropoff): the band
// behind a face seen from one side no longer outweighs the free space that views from the
// other side see beside it, which grew lips along the edges of boxes, cans and rims.
TEST_F(TsdfSurface, TheWeightDropoffKeepsEdgesWhereTheyAre) {
  test::AnalyticScene box;
  box.sphere = false;
  auto extentError = [&](bool dropoff, double* mean_m) {
    const Mesh m = meshOf(box, {.voxel_m = 0.008, .min_weight = 1, .max_blocks = 4096, .weight_dropoff = dropoff});
    double worst = 0, sum = 0;
    for (const auto& p : m.positions) {
      worst = std::max(worst, (p.cast<double>().cwiseAbs() - box.half_m).maxCoeff());
      sum += box.distance(p.cast<double>());
    }
    *mean_m = sum / double(m.positions.size());
    return worst;
  };
  double mean_on = 0, mean_off = 0;
  const double on = extentError(true, &mean_on), off = extentError(false, &mean_off);
  // Measured: the extent 0.8 voxels out with the drop-off, 1.8 without; mean 1.0 / 2.5 mm.
  EXPECT_LT(on, 0.008) << "without the drop-off " << off;
  EXPECT_LT(on, 0.6 * off);
  EXPECT_LT(mean_on, 0.0015) << "without the drop-off " << mean_off;
}

// Depth noise near the truncation (a Kinect's 14 mm at 3 m against 16 mm at 4 mm voxels), seen
// from inside a sphere as a room's walls are: samples to one sigma past -mu behind the surface
// count, clamped to -mu as those in front are to +mu. Cut at -mu, they pushed the wall away from
// the cameras.
TEST_F(TsdfSurface, DepthNoiseNearTheTruncationLeavesTheSurfaceUnbiased) {
  test::AnalyticScene room;
  room.inside = true, room.radius_m = 0.8;
  tsdf::TsdfConfig config{.voxel_m = 0.008, .min_weight = 3, .max_blocks = 16384};
  config.noise_a_m = 0.025, config.noise_b_per_m = 0.0, config.weight_reference_m = 0.0;  // sigma 25 mm, mu 32 mm
  const Intrinsics K = test::centredCamera(96, 72, 90.0);
  tsdf::TsdfEngine engine(ctx(), K, config);
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, float(config.noise_a_m));
  // Cameras near the centre looking out along the directions of viewsAround's cameras.
  std::vector<Eigen::Isometry3d> views;
  for (const Eigen::Isometry3d& out : test::viewsAround(1.0, 3, 8))
    views.push_back(test::lookAt(0.1 * out.linear().col(1), out.translation()));
  for (int pass = 0; pass < 4; ++pass)
    for (size_t i = 0; i < views.size(); ++i) {
      Frame f = test::renderView(room, K, views[i], int(i));
      for (float& d : f.depth.data)
        if (d > 0) d += noise(rng);
      engine.integrate(f, views[i]);
    }
  const Mesh m = engine.extractMesh();
  ASSERT_GT(m.positions.size(), 10000u);
  double signed_sum = 0;
  for (const auto& p : m.positions) signed_sum += p.cast<double>().norm() - room.radius_m;
  // Measured: 1.2 mm away from the cameras (0.2 mm with three sigma); 5.1 mm with the cut at -mu.
  EXPECT_LT(std::abs(signed_sum / double(m.positions.size())), 0.002);
}
