// Trajectory files: write -> read round trips for every format, the real data files, and the
// one-line errors for bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "core/io/trajectory_io.h"
#include "core/types/error.h"
#include "tests/support/test_support.h"

namespace fs = std::filesystem;
using namespace vklabel;

namespace {

Trajectory randomTrajectory(size_t n, double fps, bool tum_stamps) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  Trajectory traj;
  for (size_t k = 0; k < n; ++k) {
    StampedPose p;
    // TUM stamps: arbitrary decimals around a real epoch time; other formats: k / fps.
    p.timestamp = tum_stamps ? 1305031102.160407 + 0.0331 * double(k) + 1e-7 * u(rng) : double(k) / fps;
    p.T_world_camera.linear() = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    p.T_world_camera.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
    traj.poses.push_back(p);
  }
  return traj;
}

void expectSameTrajectory(const Trajectory& a, const Trajectory& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_NEAR(a.poses[k].timestamp, b.poses[k].timestamp, 1e-9) << "pose " << k;
    EXPECT_LE((a.poses[k].T_world_camera.matrix() - b.poses[k].T_world_camera.matrix()).cwiseAbs().maxCoeff(), 1e-9)
        << "pose " << k;
  }
}

void writeText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

// Runs f, expects a vklabel::Error whose message contains every one of `parts`.
template <typename F>
void expectError(F f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "no vklabel::Error thrown";
  } catch (const Error& e) {
    for (const auto& part : parts) EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
        << "message '" << e.what() << "' lacks '" << part << "'";
  }
}

const char* kIdentityMatrix = "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";

}  // namespace

TEST(TrajectoryIo, TumRoundTrip) {
  const fs::path dir = test::freshOutputDir("traj_io_tum");
  const Trajectory traj = randomTrajectory(50, 30.0, true);
  const std::string path = (dir / "t.txt").string();
  io::writeTumTrajectory(path, traj);
  EXPECT_EQ(io::detectTrajectoryFormat(path), io::TrajectoryFormat::Tum);
  expectSameTrajectory(traj, io::readTumTrajectory(path));
  expectSameTrajectory(traj, io::readTrajectory(path));
}

TEST(TrajectoryIo, SevenScenesRoundTrip) {
  const fs::path dir = test::freshOutputDir("traj_io_7scenes") / "poses";
  const Trajectory traj = randomTrajectory(12, 30.0, false);
  io::writeSevenScenesPoses(dir.string(), traj);
  EXPECT_TRUE(fs::exists(dir / "frame-000011.pose.txt"));
  EXPECT_EQ(io::detectTrajectoryFormat(dir.string()), io::TrajectoryFormat::SevenScenes);
  expectSameTrajectory(traj, io::readSevenScenesPoses(dir.string(), 30.0));
  expectSameTrajectory(traj, io::readTrajectory(dir.string(), 30.0));
  // Writing fewer poses over it would leave stale frames behind: refused.
  Trajectory shorter = traj;
  shorter.poses.resize(5);
  expectError([&] { io::writeSevenScenesPoses(dir.string(), shorter); },
              {"poses/frame-0000", "beyond the 5 being written"});
}

TEST(TrajectoryIo, RedwoodRoundTrip) {
  const fs::path dir = test::freshOutputDir("traj_io_redwood");
  const Trajectory traj = randomTrajectory(20, 15.0, false);
  const std::string path = (dir / "t.log").string();
  io::writeRedwoodLog(path, traj);
  EXPECT_EQ(io::detectTrajectoryFormat(path), io::TrajectoryFormat::RedwoodLog);
  expectSameTrajectory(traj, io::readRedwoodLog(path, 15.0));
  expectSameTrajectory(traj, io::readTrajectory(path, 15.0));
}

TEST(TrajectoryIo, RealFiles) {
  VKLABEL_REQUIRE_DATA(tum, "tum-trajectories/freiburg1_xyz-groundtruth.txt");
  VKLABEL_REQUIRE_DATA(log, "open3d-rgbd/trajectory.log");
  VKLABEL_REQUIRE_DATA(odo, "open3d-rgbd/odometry.log");
  VKLABEL_REQUIRE_DATA(seven, "7scenes-redkitchen-seq01");

  const Trajectory t = io::readTrajectory(tum.string());
  ASSERT_EQ(t.size(), 3000u);
  EXPECT_DOUBLE_EQ(t.poses[0].timestamp, 1305031098.6659);
  EXPECT_NEAR(t.poses[0].T_world_camera.translation().x(), 1.3563, 1e-12);

  EXPECT_EQ(io::detectTrajectoryFormat(log.string()), io::TrajectoryFormat::RedwoodLog);
  const Trajectory r = io::readTrajectory(log.string());
  ASSERT_EQ(r.size(), 5u);
  EXPECT_DOUBLE_EQ(r.poses[4].timestamp, 4.0 / 30.0);
  EXPECT_NEAR(r.poses[0].T_world_camera.translation().z(), 2.1264800183565487, 1e-12);
  EXPECT_EQ(io::readTrajectory(odo.string()).size(), 5u);  // tab separated, 6 digits

  // 7-Scenes poses deviate from orthonormal by up to 2.4e-4: accepted and re-orthonormalised.
  const Trajectory s = io::readTrajectory(seven.string());
  ASSERT_EQ(s.size(), 500u);
  EXPECT_DOUBLE_EQ(s.poses[499].timestamp, 499.0 / 30.0);
  const Eigen::Matrix3d R = s.poses[0].T_world_camera.rotation();
  EXPECT_LE((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(s.poses[0].T_world_camera.translation().x(), -0.34045634, 1e-12);
  EXPECT_NEAR(R(0, 0), 0.9093129, 1e-3);
}

TEST(TrajectoryIo, TumBadInput) {
  const fs::path dir = test::freshOutputDir("traj_io_bad_tum");
  auto check = [&](const std::string& name, const std::string& text, std::initializer_list<std::string> parts) {
    const std::string path = (dir / name).string();
    writeText(path, text);
    expectError([&] { io::readTumTrajectory(path); }, parts);
  };
  const std::string good = "# header\n1.0 0 0 0 0 0 0 1\n";
  check("malformed.txt", good + "2.0 0 abc 0 0 0 0 1\n", {"malformed.txt:3:", "ty", "'abc' is not a number"});
  check("count.txt", good + "2.0 0 0 0 0 0 1\n", {"count.txt:3:", "7 values, expected 8"});
  check("nan.txt", good + "\n2.0 0 0 nan 0 0 0 1\n", {"nan.txt:4:", "tz", "NaN/Inf"});
  check("inf.txt", "inf 0 0 0 0 0 0 1\n", {"inf.txt:1:", "timestamp", "NaN/Inf"});
  check("zero_quat.txt", good + "2.0 0 0 0 0 0 0 0\n", {"zero_quat.txt:3:", "quaternion", "norm 0"});
  check("long_quat.txt", good + "2.0 0 0 0 0 0 0 1.01\n", {"long_quat.txt:3:", "norm 1.01"});
  check("empty.txt", "# nothing\n\n", {"empty.txt", "no poses"});
  expectError([&] { io::readTumTrajectory((dir / "missing.txt").string()); }, {"missing.txt", "no such file"});
  expectError([&] { io::readTrajectory((dir / "missing.txt").string()); }, {"missing.txt", "no such file"});

  // Within 1e-3 of unit norm (files rounded to a few decimals): normalised.
  writeText(dir / "rounded.txt", "1.0 0 0 0 0 0 0.0001 1.0004\n");
  const Trajectory t = io::readTumTrajectory((dir / "rounded.txt").string());
  EXPECT_NEAR(Eigen::Quaterniond(t.poses[0].T_world_camera.rotation()).norm(), 1.0, 1e-12);
}

TEST(TrajectoryIo, MatrixBadInput) {
  const fs::path dir = test::freshOutputDir("traj_io_bad_matrix");
  auto seven = [&](const std::string& name, const std::string& text, std::initializer_list<std::string> parts) {
    const fs::path folder = dir / name;
    writeText(folder / "frame-000000.pose.txt", kIdentityMatrix);
    writeText(folder / "frame-000001.pose.txt", text);
    expectError([&] { io::readSevenScenesPoses(folder.string()); }, parts);
  };
  seven("scaled", "2 0 0 0\n0 2 0 0\n0 0 2 0\n0 0 0 1\n", {"frame-000001.pose.txt:1:", "not orthonormal"});
  seven("reflection", "-1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n", {"frame-000001.pose.txt:1:", "reflection"});
  seven("bottom", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 1 1\n", {"frame-000001.pose.txt:1:", "bottom row"});
  seven("short_row", "1 0 0 0\n0 1 0\n0 0 1 0\n0 0 0 1\n", {"frame-000001.pose.txt:2:", "3 values, expected 4"});
  seven("nan", "1 0 0 0\n0 1 0 0\n0 0 1 -nan\n0 0 0 1\n", {"frame-000001.pose.txt:3:", "NaN/Inf"});
  seven("truncated", "1 0 0 0\n0 1 0 0\n", {"frame-000001.pose.txt:2:", "2 matrix rows, expected 4"});
  seven("extra", std::string(kIdentityMatrix) + "1 2 3 4\n", {"frame-000001.pose.txt:5:", "extra line"});
  expectError([&] { io::readSevenScenesPoses((dir / "nowhere").string()); }, {"nowhere", "no such folder"});
  fs::create_directories(dir / "empty");
  expectError([&] { io::readTrajectory((dir / "empty").string()); }, {"empty", "no frame-NNNNNN.pose.txt"});

  auto redwood = [&](const std::string& name, const std::string& text, std::initializer_list<std::string> parts) {
    const std::string path = (dir / name).string();
    writeText(path, text);
    expectError([&] { io::readRedwoodLog(path); }, parts);
  };
  const std::string first = std::string("0 0 1\n") + kIdentityMatrix;
  redwood("shear.log", first + "1 1 2\n1 0.5 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n", {"shear.log:6:", "not orthonormal"});
  redwood("header.log", first + "1 x 2\n" + kIdentityMatrix, {"header.log:6:", "3 integers"});
  redwood("truncated.log", first + "1 1 2\n1 0 0 0\n", {"truncated.log:7:", "file ends inside", "line 6"});
  redwood("value.log", first + "1 1 2\n1 0 0 0\n0 1 0 0\n0 0 1 1e999\n0 0 0 1\n", {"value.log:9:", "out of the range"});
}
