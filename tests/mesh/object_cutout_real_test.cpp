// The cut-out on real data: the YCB-Video frame's depth triangulated into a scene mesh, the table
// from a plane fit, the mug cut out and measured against the YCB model at its true pose.
#include <gtest/gtest.h>

#include "core/align/cloud.h"
#include "core/align/table.h"
#include "core/mesh/geometry.h"
#include "core/mesh/object_cutout.h"
#include "tests/mesh/cutout_test_util.h"
#include "tests/support/align_test_util.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

// Neighbouring valid pixels whose depths differ by less than 2 % become two triangles facing the
// camera; the camera frame is the world frame.
Mesh depthMesh(const Frame& f) {
  const Intrinsics& K = f.intrinsics;
  Mesh m;
  m.name = "ycbv 000001 depth";
  std::vector<int> index(f.depth.data.size(), -1);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const float z = f.depth.at(u, v);
      if (!(z > 0)) continue;
      index[size_t(v) * size_t(K.width) + size_t(u)] = int(m.positions.size());
      m.positions.emplace_back(float((u - K.cx) / K.fx * z), float((v - K.cy) / K.fy * z), z);
      m.colors.push_back(Eigen::Vector3f(f.color.at(u, v, 0), f.color.at(u, v, 1), f.color.at(u, v, 2)) / 255.0f);
    }
  const auto at = [&](int u, int v) { return index[size_t(v) * size_t(K.width) + size_t(u)]; };
  const auto similar = [&](int a, int b, int c) {
    const float za = m.positions[size_t(a)].z(), zb = m.positions[size_t(b)].z(), zc = m.positions[size_t(c)].z();
    return std::max({za, zb, zc}) - std::min({za, zb, zc}) < 0.02f * za;
  };
  for (int v = 0; v + 1 < K.height; ++v)
    for (int u = 0; u + 1 < K.width; ++u) {
      const int p00 = at(u, v), p10 = at(u + 1, v), p01 = at(u, v + 1), p11 = at(u + 1, v + 1);
      if (p00 >= 0 && p01 >= 0 && p10 >= 0 && similar(p00, p01, p10)) m.triangles.emplace_back(p00, p01, p10);
      if (p10 >= 0 && p01 >= 0 && p11 >= 0 && similar(p10, p01, p11)) m.triangles.emplace_back(p10, p01, p11);
    }
  return m;
}

TEST(ObjectCutoutReal, YcbvMugFromOneDepthFrame) {
  VKLABEL_REQUIRE_DATA(dir, "ycbv-frames");
  const test::YcbvFrame f = test::loadYcbvFrame(dir, "000001");
  const Mesh scene = depthMesh(f.frame);

  // The table: a plane fit around a table point right of the foam brick.
  const align::SceneCloud cloud = align::cloudFromDepth(f.frame, Eigen::Isometry3d::Identity());
  const float z = f.frame.depth.at(580, 300);
  ASSERT_GT(z, 0);
  const Intrinsics& K = f.frame.intrinsics;
  const Eigen::Vector3d table_click((580 - K.cx) / K.fx * z, (300 - K.cy) / K.fy * z, z);
  const align::TablePlane table = align::fitTablePlane(cloud, table_click);

  // The YCB model points of the mug at its true pose, in the table frame.
  const auto it = std::find_if(f.objects.begin(), f.objects.end(), [](const auto& o) { return o.name == "025_mug"; });
  ASSERT_NE(it, f.objects.end());
  const Eigen::Isometry3d T_table_object = table.T_world_table.inverse() * it->T_camera_object;
  std::vector<Eigen::Vector3d> model;
  for (const Eigen::Vector3d& p : test::readXyz(dir / "points" / "025_mug.xyz")) model.push_back(T_table_object * p);
  Eigen::Vector3d lo = model.front(), hi = lo, centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : model) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p), centre += p / double(model.size());
  double radius = 0;
  for (const Eigen::Vector3d& p : model) radius = std::max(radius, (p - centre).head<2>().norm());

  mesh::CutoutCrop crop;
  crop.click_world = table.T_world_table * centre;
  crop.radius_m = radius + 0.01;
  const mesh::ObjectCutout cut = mesh::cutOutObject(scene, table.T_world_table, crop);
  const Eigen::Vector3d model_extent = hi - lo;
  const Eigen::Vector3f extent = mesh::bounds(cut.mesh).extent();
  std::printf("mug: model %.3f x %.3f x %.3f m (bottom %.4f m above the fitted table), cut %.3f x %.3f x %.3f m, "
              "%zu triangles, %zu parts dropped, %zu bottom loops\n",
              model_extent.x(), model_extent.y(), model_extent.z(), lo.z(), extent.x(), extent.y(), extent.z(),
              cut.mesh.triangles.size(), cut.dropped_parts, cut.bottom_loops);
  // One view sees the front and the inside of the mug: the height is whole, the footprint is not
  // larger than the model's.
  EXPECT_NEAR(extent.z(), model_extent.z(), 0.01);
  EXPECT_LE(extent.head<2>().norm(), model_extent.head<2>().norm() + 0.01);
  EXPECT_GE(extent.head<2>().norm(), 0.6 * model_extent.head<2>().norm());
  // The back of the mug is not in the frame, so its rim on the table is an open arc: that is
  // reported, and nothing is closed.
  EXPECT_EQ(cut.bottom_loops, 0u);
  ASSERT_EQ(cut.warnings.size(), 1u);
  EXPECT_NE(cut.warnings[0].find("do not close into loops"), std::string::npos) << cut.warnings[0];
  // Where the mug stands: the frame origin is inside the model's footprint.
  const Eigen::Vector3d origin = (table.T_world_table.inverse() * cut.T_world_object).translation();
  EXPECT_LT((origin - centre).head<2>().norm(), radius);
}

}  // namespace
}  // namespace vklabel
