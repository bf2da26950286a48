// Pixels to world points (core/align/pick, `vklabel align SCENE pick`) on a made-up frame with
// known depth and on the real 7-Scenes kitchen with its ground-truth poses, and the table fit's
// checks on that kitchen: a counter click is stored, a cabinet-front click is refused unless
// --accept-failed.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/align/pick.h"
#include "core/io/frame_source.h"
#include "core/scene/scene.h"
#include "core/types/error.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;

Frame planeFrame() {
  Frame f;
  f.index = 7;
  f.intrinsics.width = 64, f.intrinsics.height = 48;
  f.intrinsics.fx = 50, f.intrinsics.fy = 55, f.intrinsics.cx = 31.5, f.intrinsics.cy = 23.5;
  f.depth = ImageF32(64, 48);
  for (float& d : f.depth.data) d = 1.25f;
  return f;
}

TEST(Pick, MedianDepthThroughThePose) {
  Frame f = planeFrame();
  f.depth.at(40, 10) = 3.0f;  // a flying pixel at the picked pixel itself
  f.depth.at(41, 11) = 0.0f;  // and a dropout beside it
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  T_world_camera.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T_world_camera.translation() = Eigen::Vector3d(0.3, -0.2, 1.1);
  const align::PixelPick p = align::pickPixel(f, T_world_camera, {40, 10});
  EXPECT_EQ(p.valid_depths, 24);
  EXPECT_FLOAT_EQ(float(p.depth_m), 1.25f);
  const Eigen::Vector3d expected_camera((40 - 31.5) / 50 * 1.25, (10 - 23.5) / 55 * 1.25, 1.25);
  EXPECT_LT((p.p_camera - expected_camera).norm(), 1e-9);
  EXPECT_LT((p.p_world - T_world_camera * expected_camera).norm(), 1e-9);
}

TEST(Pick, ErrorsNameFramePixelAndTheNearestDepth) {
  Frame f = planeFrame();
  for (int v = 5; v < 30; ++v)
    for (int u = 10; u < 30; ++u) f.depth.at(u, v) = 0.0f;
  try {
    align::pickPixel(f, Eigen::Isometry3d::Identity(), {20, 12});
    FAIL() << "no depth: expected an error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("frame 7, pixel 20,12: no valid depth within 2 pixels"), std::string::npos) << m;
    EXPECT_NE(m.find("nearest pixel with depth is 20,4"), std::string::npos) << m;
  }
  try {
    align::pickPixel(f, Eigen::Isometry3d::Identity(), {64, 3});
    FAIL() << "outside: expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 7, pixel 64,3: outside the 64x48 image"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(align::parsePixel("12", "--pixel"), Error);
  EXPECT_EQ(align::parsePixels("1,2; 3 4", "--pixels").size(), 2u);
}

// A scene folder over the shared 7-Scenes log, its ground-truth poses as the trajectory.
class KitchenPick : public ::testing::Test {
 protected:
  void SetUp() override {
    VKLABEL_REQUIRE_DATA(kitchen, "7scenes-redkitchen-seq01");
    data_ = kitchen;
    dir_ = test::freshOutputDir("align-pick-kitchen");
    std::ofstream(dir_ / "scene.yaml") << "log: " << data_.string() << "\ntrajectory: " << data_.string() << "\n";
  }
  int run(const std::string& args, std::string* out) {
    return test::runCommand(test::vklabelBinary() + " align " + dir_.string() + " " + args, out);
  }
  // T_world_camera from the frame's own pose file, read here rather than through io.
  Eigen::Isometry3d groundTruth(int frame) const {
    char name[64];
    std::snprintf(name, sizeof(name), "frame-%06d.pose.txt", frame);
    std::ifstream in(data_ / name);
    Eigen::Matrix4d M;
    for (int k = 0; k < 16; ++k) in >> M(k / 4, k % 4);
    Eigen::Isometry3d T;
    T.matrix() = M;
    return T;
  }
  fs::path data_, dir_;
};

TEST_F(KitchenPick, WorldPointIsTheDepthThroughTheGroundTruthPose) {
  const auto log = io::openLog(data_.string());
  for (const auto& [frame, u, v] : {std::tuple{0, 400, 300}, std::tuple{250, 400, 420}, std::tuple{380, 240, 300}}) {
    std::string out;
    ASSERT_EQ(run("pick --frame " + std::to_string(frame) + " --pixel " + std::to_string(u) + "," +
                      std::to_string(v),
                  &out),
              0)
        << out;
    Eigen::Vector3d p;
    char comma;
    std::istringstream(out) >> p.x() >> comma >> p.y() >> comma >> p.z();
    const Frame f = log->read(size_t(frame));
    const Intrinsics& K = f.intrinsics;
    const double d = f.depth.at(u, v);  // flat counter: the window's median is the centre's depth
    ASSERT_GT(d, 0.1);
    const Eigen::Vector3d expected = groundTruth(frame) * Eigen::Vector3d((u - K.cx) / K.fx * d, (v - K.cy) / K.fy * d, d);
    EXPECT_LT((p - expected).norm(), 0.005) << "frame " << frame << ": " << out;
  }
  std::string out;
  ASSERT_EQ(run("pick --frame 0 --pixel 400,300 --pixel 560,300 --json", &out), 0) << out;
  EXPECT_NE(out.find("\"frame\": 0"), std::string::npos) << out;
  EXPECT_NE(out.find("\"pixel\": [560, 300]"), std::string::npos) << out;

  EXPECT_EQ(run("pick --frame 0 --pixel 400,60", &out), 1);
  EXPECT_NE(out.find("frame 0, pixel 400,60: no valid depth"), std::string::npos) << out;
  EXPECT_NE(out.find("nearest pixel with depth is 400,68"), std::string::npos) << out;
  EXPECT_EQ(run("pick --frame 500 --pixel 1,1", &out), 1);
  EXPECT_NE(out.find("--frame 500 is outside the log's frames 0..499"), std::string::npos) << out;
}

TEST_F(KitchenPick, TableRefusesAWallUnlessAccepted) {
  std::string out;
  // A cabinet front facing the first camera: refused, scene.yaml without a table frame.
  EXPECT_EQ(run("table --frame 0 --pixel 80,180 --cloud-frame 0", &out), 1);
  EXPECT_NE(out.find("table: refused, nothing stored"), std::string::npos) << out;
  EXPECT_NE(out.find("faces the camera like a wall"), std::string::npos) << out;
  EXPECT_FALSE(scene::loadScene(dir_.string()).T_world_table);

  // The counter: stored; its normal is the up direction of the cameras (7-Scenes' world has no up axis).
  ASSERT_EQ(run("table --frame 0 --pixel 400,300 --cloud-frame 0", &out), 0) << out;
  EXPECT_NE(out.find("-> pass"), std::string::npos) << out;
  const auto counter = scene::loadScene(dir_.string()).T_world_table;
  ASSERT_TRUE(counter);
  const Eigen::Vector3d up = -groundTruth(0).linear().col(1);
  EXPECT_GT(counter->linear().col(2).dot(up), std::cos(40 * M_PI / 180)) << out;

  // --accept-failed stores the wall, with a warning.
  ASSERT_EQ(run("table --frame 0 --pixel 80,180 --cloud-frame 0 --accept-failed", &out), 0) << out;
  EXPECT_NE(out.find("warning: table failed its checks"), std::string::npos) << out;
  const auto wall = scene::loadScene(dir_.string()).T_world_table;
  ASSERT_TRUE(wall);
  EXPECT_LT(std::abs(wall->linear().col(2).dot(counter->linear().col(2))), 0.5);
}

}  // namespace
}  // namespace vklabel
