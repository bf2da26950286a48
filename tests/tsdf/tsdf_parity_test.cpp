// GPU TSDF integration and marching cubes against the CPU reference (core/tsdf/reference) on a
// small case: a sphere seen from a few views, with colour.
#include <gtest/gtest.h>

#include <cmath>
#include <unordered_set>

#include "core/tsdf/reference/tsdf_reference.h"
#include "core/tsdf/tsdf_engine.h"
#include "core/tsdf/voxel_codec.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"
#include "tests/tsdf/analytic_views.h"

using namespace vklabel;

namespace {

class TsdfParity : public test::GpuTest {
 protected:
  void expectParity(const tsdf::TsdfConfig& config);
};

// Positions on a 0.1 mm grid, for matching vertices up to float rounding.
int64_t cell(const Eigen::Vector3f& p, const Eigen::Vector3i& d) {
  const Eigen::Vector3i q = (p / 1e-4f).array().round().cast<int>().matrix() + d;
  return (int64_t(q.x() + 100000) << 40) | (int64_t(q.y() + 100000) << 20) | int64_t(q.z() + 100000);
}

bool sameColor(uint32_t a, uint32_t b) {
  if ((a >> VKL_TSDF_COUNT_SHIFT) != (b >> VKL_TSDF_COUNT_SHIFT)) return false;
  for (int shift = 0; shift < 24; shift += 8)
    if (std::abs(int((a >> shift) & 0xff) - int((b >> shift) & 0xff)) > 1) return false;
  return true;
}

}  // namespace

void TsdfParity::expectParity(const tsdf::TsdfConfig& config) {
  Intrinsics K = test::centredCamera(80, 60, 70.0);
  K.cx += 0.23, K.cy -= 0.17;  // off the grid's symmetry, as real cameras are
  test::AnalyticScene sphere;
  tsdf::TsdfEngine gpu(ctx(), K, config);
  tsdf::reference::ReferenceVolume cpu(config);
  const auto views = test::viewsAround(0.5, 1, 4);
  for (size_t i = 0; i < views.size(); ++i) {
    const Frame f = test::renderView(sphere, K, views[i], int(i));
    gpu.integrate(f, views[i]);
    cpu.integrate(f, views[i]);
  }
  const tsdf::BlockVoxels got = gpu.volume().download();
  const tsdf::BlockVoxels& want = cpu.blocks();
  const tsdf::VoxelCodec codec(config);
  ASSERT_EQ(got.size(), want.size());
  ASSERT_GT(want.size(), 20u);
  size_t observed = 0, differ = 0;
  for (const auto& [b, voxels] : want) {
    ASSERT_TRUE(got.count(b)) << "block " << b.transpose() << " missing on the GPU";
    const auto& stored = got.at(b);
    for (size_t i = 0; i < voxels.size(); ++i) {
      const tsdf::VoxelValue g = codec.unpack(stored[i]), w = codec.unpack(voxels[i]);
      observed += w.weight > 0;
      // A voxel whose projection lands on a pixel border may round to the other pixel.
      // The inverse-variance weights are float quotients, which the device may round differently
      // by an ulp: weights match relatively, colours to one level, the frame counts exactly.
      // Behind the surface the weight drop-off is linear in the signed distance, whose rounding
      // differs by about 1e-7 m: weights there also match absolutely. Each may round to the
      // neighbouring step of its 16 bits.
      differ += std::abs(g.weight - w.weight) > 1e-5f * w.weight + 2e-5f + codec.weight_per_step ||
                std::abs(g.tsdf - w.tsdf) > 1e-4f + codec.tsdf_per_step || !sameColor(g.color, w.color);
    }
  }
  EXPECT_GT(observed, 5000u);
  EXPECT_LE(differ, observed / 1000) << differ << " of " << observed << " observed voxels differ";

  const Mesh gm = gpu.extractMesh(), cm = cpu.extractMesh();
  ASSERT_GT(cm.triangles.size(), 500u);
  EXPECT_NEAR(double(gm.triangles.size()), double(cm.triangles.size()), 0.002 * double(cm.triangles.size()));
  EXPECT_NEAR(double(gm.positions.size()), double(cm.positions.size()), 0.002 * double(cm.positions.size()));
  std::unordered_set<int64_t> ref;
  for (const auto& p : cm.positions) ref.insert(cell(p, Eigen::Vector3i::Zero()));
  size_t matched = 0;
  for (const auto& p : gm.positions) {
    bool found = false;
    for (int dx = -1; dx <= 1 && !found; ++dx)
      for (int dy = -1; dy <= 1 && !found; ++dy)
        for (int dz = -1; dz <= 1 && !found; ++dz) found = ref.count(cell(p, {dx, dy, dz})) > 0;
    matched += found;
  }
  EXPECT_GE(matched, gm.positions.size() * 998 / 1000) << matched << " of " << gm.positions.size();
}

// The default sensor model: at 0.4-0.5 m the observations weigh about 2.4 each (inverse variance
// relative to 1 m) and the fixed truncation covers the noise.
TEST_F(TsdfParity, IntegrationAndMarchingCubesMatchTheReference) {
  expectParity({.voxel_m = 0.01, .min_weight = 1, .max_blocks = 4096});
}

// A noisier sensor: the truncation grows with depth past the fixed one (6 sigma of 10-11 mm), in
// allocation and integration alike; and every frame weighing 1.
TEST_F(TsdfParity, DepthDependentTruncationAndUnitWeightsMatchTheReference) {
  expectParity({.voxel_m = 0.01, .min_weight = 1, .max_blocks = 4096, .noise_a_m = 0.01, .truncation_sigmas = 6.0,
                .max_sigma_m = 0.0});  // every voxel is known to 1 cm at best: no noise threshold
  expectParity({.voxel_m = 0.01, .min_weight = 2, .max_blocks = 4096, .weight_reference_m = 0.0});
}

// The noise threshold: at 0.4-0.5 m a frame weighs about 2.4 and max_sigma 1 mm asks for 3.5,
// so marching cubes takes voxels seen in two frames or more.
TEST_F(TsdfParity, TheNoiseThresholdMatchesTheReference) {
  expectParity({.voxel_m = 0.01, .min_weight = 1, .max_blocks = 4096, .max_sigma_m = 0.001});
}

TEST_F(TsdfParity, ACropKeepsOnlyTheBox) {
  const Intrinsics K = test::centredCamera(80, 60, 70.0);
  tsdf::CropBox box;
  box.min_m = Eigen::Vector3d(-1, -1, 0.0);
  box.max_m = Eigen::Vector3d(1, 1, 1);
  tsdf::TsdfConfig config{.voxel_m = 0.01, .min_weight = 1, .max_blocks = 4096, .crop = box};
  tsdf::TsdfEngine gpu(ctx(), K, config);
  tsdf::reference::ReferenceVolume cpu(config);
  for (const auto& T : test::viewsAround(0.5, 1, 4)) {
    const Frame f = test::renderView(test::AnalyticScene{}, K, T, 0);
    gpu.integrate(f, T);
    cpu.integrate(f, T);
  }
  const Mesh m = gpu.extractMesh();
  ASSERT_FALSE(m.empty());
  for (const auto& p : m.positions) ASSERT_GE(p.z(), -1e-6f);
  EXPECT_NEAR(double(m.triangles.size()), double(cpu.extractMesh().triangles.size()), 0.002 * double(m.triangles.size()));
}
