// The scene cloud on small synthetic inputs: PLY clouds (round trips, confidence and radius,
// ascii and big-endian files, errors), the scene's map with trajectory viewpoints, depth
// back-projection.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/align/cloud.h"
#include "core/align/point_index.h"
#include "core/io/trajectory_io.h"
#include "core/scene/scene.h"
#include "tests/align/align_unit_util.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;
using test::expectError;
using test::pose;

TEST(SceneCloud, PlyRoundTripWithConfidenceFilter) {
  const fs::path dir = test::freshOutputDir("align-ply");
  align::SceneCloud c;
  std::vector<float> conf;
  for (int i = 0; i < 100; ++i) {
    c.positions.emplace_back(0.01f * i, -0.02f * i, 1.0f);
    c.normals.push_back(Eigen::Vector3f(0.0f, 0.6f, -0.8f));
    c.colors.emplace_back(i / 99.0f, 0.5f, 1.0f);
    conf.push_back(float(i));
  }
  const std::string path = (dir / "map.ply").string();
  align::writePlyCloud(path, c, &conf);
  const align::SceneCloud all = align::loadPlyCloud(path);
  ASSERT_EQ(all.size(), 100u);
  EXPECT_TRUE(all.positions[42].isApprox(c.positions[42]));
  EXPECT_TRUE(all.normals[42].isApprox(c.normals[42]));
  EXPECT_NEAR(all.colors[99].x(), 1.0f, 1e-6);
  EXPECT_EQ(all.confidences, conf);
  const align::SceneCloud kept = align::loadPlyCloud(path, 60.0);
  ASSERT_EQ(kept.size(), 40u);
  EXPECT_TRUE(kept.positions.front().isApprox(c.positions[60]));
  ASSERT_EQ(kept.confidences.size(), 40u);
  EXPECT_EQ(kept.confidences.front(), 60.0f);
  align::writePlyCloud(path, c);
  EXPECT_TRUE(align::loadPlyCloud(path).confidences.empty());
  expectError([&] { align::loadPlyCloud(path, 1.0); }, "no 'confidence' property");
}

// A surfel map's radius property (vklabel fuse writes one) is kept per point; a bad one is an error.
TEST(SceneCloud, PlyRadiiAreKeptAndChecked) {
  const fs::path dir = test::freshOutputDir("align-ply-radius");
  const std::string path = (dir / "map.ply").string();
  auto write = [&](const char* second_radius) {
    std::ofstream f(path);
    f << "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
         "property float nx\nproperty float ny\nproperty float nz\nproperty float radius\nend_header\n"
         "0 0 1 0 0 -1 0.004\n0.1 0 1 0 0 -1 "
      << second_radius << "\n";
  };
  write("0.0125");
  const align::SceneCloud c = align::loadPlyCloud(path);
  ASSERT_EQ(c.radii.size(), 2u);
  EXPECT_FLOAT_EQ(c.radii[0], 0.004f);
  EXPECT_FLOAT_EQ(c.radii[1], 0.0125f);
  EXPECT_TRUE(c.confidences.empty());
  write("-0.01");
  expectError([&] { align::loadPlyCloud(path); }, "vertex 1: radius -0.01 is not a length");
}

TEST(SceneCloud, SceneMapWithTrajectoryViewpoints) {
  const fs::path dir = test::freshOutputDir("align-scene-map");
  scene::Scene s;
  s.folder = dir.string();
  s.files.log = "log";  // not read: the map is there
  scene::saveScene(s);
  align::SceneCloud c;
  std::vector<float> conf;
  for (int i = 0; i < 50; ++i) {
    c.positions.emplace_back(0.01f * i, 0, 1);
    c.normals.emplace_back(0, 0, -1);
    conf.push_back(i < 10 ? 1.0f : 20.0f);
  }
  align::writePlyCloud((dir / align::kMapFile).string(), c, &conf);
  Trajectory t;
  for (int i = 0; i < 100; ++i) {
    StampedPose p;
    p.timestamp = i / 30.0;
    p.T_world_camera.translation() << 0.01 * i, 0, 0;
    t.poses.push_back(p);
  }
  io::writeTumTrajectory((dir / "trajectory.txt").string(), t);
  std::string source;
  align::SceneCloudOptions o;
  o.min_confidence = 10.0;
  const align::SceneCloud loaded = align::loadSceneCloud(scene::loadScene(dir.string()), o, &source);
  EXPECT_EQ(loaded.size(), 40u);
  EXPECT_NE(source.find("map.ply"), std::string::npos) << source;
  EXPECT_EQ(loaded.viewpoints.size(), 50u) << "at most 64 camera centres, evenly spaced";
  EXPECT_TRUE(loaded.viewpoints[1].isApprox(Eigen::Vector3d(0.02, 0, 0)));
  o.frame = 0;  // a frame instead: needs the log
  expectError([&] { align::loadSceneCloud(scene::loadScene(dir.string()), o); }, "log");
}

TEST(SceneCloud, ReadsAsciiAndBigEndianPly) {
  const fs::path dir = test::freshOutputDir("align-ply-formats");
  {
    std::ofstream f(dir / "a.ply");
    f << "ply\nformat ascii 1.0\ncomment x\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
         "property float radius\nproperty float nx\nproperty float ny\nproperty float nz\nproperty uchar red\n"
         "property uchar green\nproperty uchar blue\nelement face 0\nproperty list uchar int vertex_indices\n"
         "end_header\n0.1 0.2 0.3 0.004 0 0 2 255 0 51\n1 2 3 0.004 0 0 0 0 0 0\n";
  }
  const align::SceneCloud a = align::loadPlyCloud((dir / "a.ply").string());
  ASSERT_EQ(a.size(), 1u) << "the surfel without a normal is dropped";
  EXPECT_TRUE(a.positions[0].isApprox(Eigen::Vector3f(0.1f, 0.2f, 0.3f)));
  EXPECT_TRUE(a.normals[0].isApprox(Eigen::Vector3f(0, 0, 1))) << "normals are normalised";
  EXPECT_TRUE(a.colors[0].isApprox(Eigen::Vector3f(1.0f, 0.0f, 0.2f)));
  {
    std::ofstream f(dir / "b.ply", std::ios::binary);
    f << "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty double x\nproperty double y\n"
         "property double z\nproperty float nx\nproperty float ny\nproperty float nz\nend_header\n";
    const auto be = [&](auto v) {
      unsigned char b[sizeof(v)];
      std::memcpy(b, &v, sizeof(v));
      std::reverse(b, b + sizeof(v));
      f.write(reinterpret_cast<const char*>(b), sizeof(v));
    };
    be(1.5), be(-2.0), be(0.25), be(1.0f), be(0.0f), be(0.0f);
  }
  const align::SceneCloud b = align::loadPlyCloud((dir / "b.ply").string());
  ASSERT_EQ(b.size(), 1u);
  EXPECT_TRUE(b.positions[0].isApprox(Eigen::Vector3f(1.5f, -2.0f, 0.25f)));
  EXPECT_TRUE(b.colors.empty());
  {
    std::ofstream f(dir / "c.ply");
    f << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 "
         "2 3\n";
  }
  expectError([&] { align::loadPlyCloud((dir / "c.ply").string()); }, "no 'nx' property");
  {
    std::ofstream f(dir / "d.ply", std::ios::binary);
    f << "ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty float x\nproperty float y\n"
         "property float z\nproperty float nx\nproperty float ny\nproperty float nz\nend_header\nabc";
  }
  expectError([&] { align::loadPlyCloud((dir / "d.ply").string()); }, "the file is truncated or its header is wrong");
}

TEST(SceneCloud, DepthBackProjectionDropsFlyingPixels) {
  // A plane at z = 1 m tilted about x, with one "flying pixel" halfway to a background at 2 m.
  Frame f;
  f.intrinsics = Intrinsics{.width = 40, .height = 30, .fx = 50, .fy = 50, .cx = 19.5, .cy = 14.5};
  f.depth = ImageF32(40, 30, 0.0f);
  for (int v = 0; v < 30; ++v)
    for (int u = 0; u < 40; ++u) {
      const double y = (v - 14.5) / 50.0;                               // ray direction component
      f.depth.at(u, v) = u < 30 ? float(1.0 / (1.0 - 0.5 * y)) : 2.0f;  // plane z = 1 + 0.5 y
    }
  f.depth.at(30, 10) = 1.5f;
  const Eigen::Isometry3d T = pose(0.1, 0.2, 0.3, 0.4, {0, 1, 0});
  const align::SceneCloud c = align::cloudFromDepth(f, T);
  ASSERT_GT(c.size(), 900u);
  const Eigen::Vector3d n_cam = Eigen::Vector3d(0, -0.5, 1).normalized();  // plane normal (z - 0.5 y = 1)
  size_t on_plane = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3d p = T.inverse() * c.positions[i].cast<double>();
    EXPECT_FALSE(std::abs(p.z() - 1.5) < 0.2) << "the flying pixel is dropped";
    if (p.z() > 1.6) continue;  // background
    ++on_plane;
    EXPECT_NEAR(p.z() - 0.5 * p.y(), 1.0, 1e-4);
    const Eigen::Vector3d n = T.linear().transpose() * c.normals[i].cast<double>();
    EXPECT_NEAR(std::abs(n.dot(n_cam)), 1.0, 1e-3);
    EXPECT_LT(n.dot(p), 0.0) << "normals face the camera";
  }
  EXPECT_GT(on_plane, 800u);
  EXPECT_EQ(c.viewpoints.size(), 1u);
  EXPECT_TRUE(c.viewpoints[0].isApprox(T.translation()));

  // Downsampling keeps one averaged point per voxel: two copies of a cloud collapse onto one.
  const align::SceneCloud twice = align::mergeClouds({c, c});
  const align::SceneCloud same = align::voxelDownsample(twice, 0.001);
  ASSERT_EQ(same.size(), c.size());
  const align::PointIndex merged(same.positions);
  for (size_t i = 0; i < c.size(); i += 50) {
    float d2 = 1;
    merged.nearest(c.positions[i], 0.01f, &d2);
    EXPECT_LT(d2, 1e-12f);
  }
  EXPECT_EQ(same.viewpoints.size(), 2u);
  EXPECT_LT(align::voxelDownsample(twice, 0.05).size(), c.size() / 2);
}

}  // namespace
}  // namespace vklabel
