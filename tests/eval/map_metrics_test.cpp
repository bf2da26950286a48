// Surfel-to-depth distances (core/eval/map_metrics.h) on a plane with a step, seen from a
// camera away from the world origin.
#include <gtest/gtest.h>

#include "core/eval/map_metrics.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

TEST(SurfelToDepth, DistanceAlongTheNormalFiltersAndEdges) {
  const Intrinsics K = test::centredCamera(64, 48, 50);
  // The true surface: z = 1 m in the camera frame, z = 1.5 m right of u = 40 (a step).
  ImageF32 depth(K.width, K.height);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) depth.at(u, v) = u < 40 ? 1.0f : 1.5f;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  T_world_camera.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T_world_camera.translation() << 0.4, -0.2, 1.0;
  auto surfel = [&](int u, int v, double z, const Eigen::Vector3d& n_camera, float conf, uint32_t time) {
    const Eigen::Vector3d p((u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z);
    SurfelPoint s;
    s.position = (T_world_camera * p).cast<float>();
    s.normal = (T_world_camera.linear() * n_camera.normalized()).cast<float>();
    s.confidence = conf;
    s.init_time = time;
    return s;
  };
  const Eigen::Vector3d facing(0, 0, -1), tilted(0, std::sin(0.5), -std::cos(0.5));
  SurfelMap map;
  map.surfels.push_back(surfel(20, 20, 1.004, facing, 10, 0));   // 4 mm behind the plane
  map.surfels.push_back(surfel(21, 22, 0.990, tilted, 10, 50));  // 10 mm along the ray, tilted normal
  map.surfels.push_back(surfel(39, 20, 1.000, facing, 10, 0));   // next to the step: left out
  map.surfels.push_back(surfel(1, 20, 1.000, facing, 10, 0));    // at the border: left out
  map.surfels.push_back(surfel(20, 30, 1.002, facing, 1, 0));    // below min_confidence 5
  map.surfels.push_back(surfel(50, 30, 1.497, facing, 10, 60));  // on the far side of the step
  const auto all = eval::surfelToDepthDistances(map, depth, K, T_world_camera, {.min_confidence = 5});
  ASSERT_EQ(all.size(), 3u);
  const Eigen::Vector3d ray2 = Eigen::Vector3d((21 - K.cx) / K.fx, (22 - K.cy) / K.fy, 1.0);
  const double want2 = 0.010 * ray2.norm() * std::abs(tilted.dot(ray2.normalized()));
  EXPECT_NEAR(all[0], 0.003, 1e-6);
  EXPECT_NEAR(all[1], 0.004, 1e-6);
  EXPECT_NEAR(all[2], want2, 1e-6);
  const auto late = eval::surfelToDepthDistances(map, depth, K, T_world_camera, {.min_confidence = 5, .min_init_time = 55});
  ASSERT_EQ(late.size(), 1u);
  EXPECT_NEAR(late[0], 0.003, 1e-6);
  EXPECT_EQ(eval::sortedQuantile(all, 0.5), all[1]);
  EXPECT_TRUE(std::isinf(eval::sortedQuantile({}, 0.5)));
}

}  // namespace
}  // namespace vklabel
