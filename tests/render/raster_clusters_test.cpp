// The compute rasteriser's packed clusters (core/render/raster_clusters.*): the packing keeps
// every triangle (decoded positions within a step of the mesh's), and the host-side culling only
// drops clusters none of whose triangles can show a pixel, checked triangle by triangle over
// random views (and a cluster said to be in front of the near plane is); it must also drop a fair
// share, or it buys nothing.
#include <gtest/gtest.h>

#include <random>

#include "core/render/raster_clusters.h"
#include "tests/support/raycast.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

using render::detail::kClusterTriangles;
using render::detail::kPackedMax;

// Vertex k of packed triangle t, in the object frame.
Eigen::Vector3d decode(const render::detail::PackedMesh& pm, size_t t, int k) {
  const Eigen::Vector3d step = (pm.hi - pm.lo) / double(kPackedMax);
  Eigen::Vector3d p;
  for (int axis = 0; axis < 3; ++axis) {
    const int bit = 21 * (3 * k + axis), w = bit / 32, sh = bit % 32;
    uint64_t q = pm.words[t * 8 + size_t(w)] >> sh;
    if (sh + 21 > 32) q |= uint64_t(pm.words[t * 8 + size_t(w) + 1]) << (32 - sh);
    p[axis] = pm.lo[axis] + double(q & kPackedMax) * step[axis];
  }
  return p;
}

TEST(RasterClusters, PackingKeepsEveryTriangle) {
  const Mesh mesh = test::makeSphere(0.05f);
  const auto pm = render::detail::packMesh(mesh);
  ASSERT_EQ(pm.words.size(), mesh.triangles.size() * 8);
  EXPECT_EQ(pm.clusters.size(), (mesh.triangles.size() + kClusterTriangles - 1) / kClusterTriangles);
  const double step = ((pm.hi - pm.lo) / double(kPackedMax)).maxCoeff();
  // Every packed vertex is a mesh vertex to within half a step per axis, and the total area stays.
  double area = 0, packed_area = 0;
  for (const auto& t : mesh.triangles)
    area += (mesh.positions[size_t(t[1])] - mesh.positions[size_t(t[0])])
                .cast<double>()
                .cross((mesh.positions[size_t(t[2])] - mesh.positions[size_t(t[0])]).cast<double>())
                .norm();
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      double best = 1e9;
      for (const auto& p : mesh.positions) best = std::min(best, (p.cast<double>() - decode(pm, t, k)).cwiseAbs().maxCoeff());
      ASSERT_LE(best, 0.5 * step + 1e-12) << "triangle " << t << " vertex " << k;
    }
    packed_area += (decode(pm, t, 1) - decode(pm, t, 0)).cross(decode(pm, t, 2) - decode(pm, t, 0)).norm();
  }
  EXPECT_NEAR(packed_area, area, 1e-6 * area);
}

TEST(RasterClusters, CullingIsConservative) {
  const Intrinsics K = test::centredCamera(160, 120, 150);
  const double near_m = 0.01;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  // A finely tessellated sphere (16 k triangles, like a scanned object) and a box (one cluster of
  // six directions: its cone is too wide to cull back faces).
  for (const Mesh& mesh : {test::makeSphere(0.05f, 64, 128), test::makeBox({0.10f, 0.15f, 0.08f})}) {
    const auto pm = render::detail::packMesh(mesh);
    size_t tested = 0, culled = 0;  // with back faces hidden
    for (int view = 0; view < 200; ++view) {
      // Camera 0.02-1 m from the object, looking near it (objects in, across and out of view).
      Eigen::Isometry3d T_co = Eigen::Isometry3d::Identity();
      T_co.linear() = Eigen::Quaterniond(Eigen::Vector4d(uni(rng), uni(rng), uni(rng), uni(rng)).normalized()).toRotationMatrix();
      T_co.translation() << 0.1 * uni(rng), 0.1 * uni(rng), 0.5 + 0.48 * uni(rng);
      for (const bool back_faces_hidden : {true, false})
        for (size_t c = 0; c < pm.clusters.size(); ++c) {
          tested += back_faces_hidden;
          const auto seen = render::detail::clusterView(pm.clusters[c], T_co, K, near_m, back_faces_hidden);
          const size_t end = std::min(mesh.triangles.size(), (c + 1) * kClusterTriangles);
          if (seen == render::detail::ClusterView::InFront) {
            for (size_t t = c * kClusterTriangles; t < end; ++t)
              for (int k = 0; k < 3; ++k)
                ASSERT_GE((T_co * decode(pm, t, k)).z(), near_m) << "view " << view << " triangle " << t << " needs clipping";
          }
          if (seen != render::detail::ClusterView::Hidden) continue;
          culled += back_faces_hidden;
          for (size_t t = c * kClusterTriangles; t < end; ++t) {
            Eigen::Vector3d v[3];
            for (int k = 0; k < 3; ++k) v[k] = T_co * decode(pm, t, k);
            const double facing = (v[1] - v[0]).cross(v[2] - v[0]).dot(v[0]);
            // Degenerate triangles (the sphere's poles) cover nothing.
            const bool hidden = facing == 0 || (back_faces_hidden && facing > 0);
            // Outside: all three vertices behind the near plane or beyond one image border.
            auto allBeyond = [&](auto&& beyond) { return beyond(v[0]) && beyond(v[1]) && beyond(v[2]); };
            const bool outside =
                allBeyond([&](const Eigen::Vector3d& p) { return p.z() < near_m; }) ||
                allBeyond([&](const Eigen::Vector3d& p) { return K.fx * p.x() + (K.cx + 0.5) * p.z() < 0; }) ||
                allBeyond([&](const Eigen::Vector3d& p) { return -K.fx * p.x() + (K.width - 0.5 - K.cx) * p.z() < 0; }) ||
                allBeyond([&](const Eigen::Vector3d& p) { return K.fy * p.y() + (K.cy + 0.5) * p.z() < 0; }) ||
                allBeyond([&](const Eigen::Vector3d& p) { return -K.fy * p.y() + (K.height - 0.5 - K.cy) * p.z() < 0; });
            ASSERT_TRUE(hidden || outside) << "view " << view << " cluster " << c << " triangle " << t
                                           << " can show a pixel but was culled";
          }
        }
    }
    if (pm.clusters.size() > 100) {
      EXPECT_GT(double(culled) / double(tested), 0.3) << "the culling should drop a fair share of the sphere";
    }
  }
}

}  // namespace
}  // namespace vklabel
