// Mesh accuracy by hand: a plane seen by a camera against copies of it moved along its normal
// and cut in half, where the distances and the covered fraction are known.
#include <gtest/gtest.h>

#include "core/eval/mesh_metrics.h"
#include "core/types/error.h"

using namespace vklabel;

namespace {

// A wall 1 m in front of a 64x48 camera (z = 1 in its frame), as a depth image.
Mesh trueWall() {
  Intrinsics K{64, 48, 50, 50, 31.5, 23.5};
  Mesh truth;
  eval::addDepthSurface(truth, ImageF32(64, 48, 1.0f), K, Eigen::Isometry3d::Identity(), {.pixel_stride = 1});
  return truth;
}

// A 2 x 2 m square in the plane z = z0, from x = x0, in 2 triangles per 5 cm cell.
Mesh square(double z0, double x0 = -1.0) {
  Mesh m;
  const int n = 41;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) m.positions.emplace_back(float(x0 + (1.0 - x0) * i / (n - 1)), float(-1.0 + 2.0 * j / (n - 1)), float(z0));
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      m.triangles.emplace_back(a, a + n, a + 1);
      m.triangles.emplace_back(a + 1, a + n, a + n + 1);
    }
  return m;
}

}  // namespace

TEST(MeshMetrics, DepthSurfaceIsTheSeenPlane) {
  const Mesh truth = trueWall();
  EXPECT_EQ(truth.positions.size(), 64u * 48u);
  EXPECT_EQ(truth.triangles.size(), 2u * 63u * 47u);
  for (const auto& p : truth.positions) ASSERT_FLOAT_EQ(p.z(), 1.0f);
}

TEST(MeshMetrics, OffsetAndHalfCoverage) {
  const Mesh truth = trueWall();  // spans x, y in about +-0.63 m, +-0.47 m
  // 2 mm in front: every distance 2 mm, everything covered within 5 mm.
  const Mesh wall = square(0.998);
  eval::MeshAccuracy a = eval::meshAccuracy(wall, truth);
  EXPECT_EQ(a.mesh_vertices, wall.positions.size());
  EXPECT_NEAR(a.completeness, 1.0, 1e-9);
  // Vertices beyond the seen wall are farther (to its border): accuracy counts them.
  EXPECT_GT(a.mean_m, 0.002);
  const Mesh inside = square(0.998, 0.0);  // x >= 0 only
  a = eval::meshAccuracy(inside, truth);
  EXPECT_NEAR(a.completeness, 0.5, 0.03);
  // 1 cm away: nothing within 5 mm; the nearest distance is 1 cm exactly where the truth is.
  a = eval::meshAccuracy(square(1.01), truth);
  EXPECT_EQ(a.completeness, 0.0);
  // A copy of the truth itself: all distances zero.
  a = eval::meshAccuracy(truth, truth);
  EXPECT_NEAR(a.mean_m, 0.0, 1e-6);
  EXPECT_NEAR(a.p95_m, 0.0, 1e-6);
  EXPECT_EQ(a.completeness, 1.0);
  EXPECT_THROW(eval::meshAccuracy(Mesh{}, truth), Error);
}

TEST(MeshMetrics, PointToTriangleNotToVertex) {
  const Mesh truth = trueWall();
  // One big triangle 3 mm in front: far from every true vertex but close to all of them.
  Mesh big;
  big.positions = {{-5, -5, 0.997f}, {5, -5, 0.997f}, {0, 5, 0.997f}};
  big.triangles = {{0, 2, 1}};
  const eval::MeshAccuracy a = eval::meshAccuracy(big, truth);
  EXPECT_EQ(a.completeness, 1.0);
}
