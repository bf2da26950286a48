// Pose refinement against the finished map (core/fusion/refine_poses.h, fuse_job's final pass):
// a per-frame jitter injected into exact poses is taken out, a frame that fails the tracking
// gates keeps its pose, and the fuse job writes the refined poses and says which it kept.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/fusion/fuse_job.h"
#include "core/fusion/fusion_engine.h"
#include "core/fusion/refine_poses.h"
#include "core/fusion/surfel_codec.h"
#include "core/io/folder_writer.h"
#include "core/io/trajectory_io.h"
#include "core/types/error.h"
#include "tests/fusion/stage_fixtures.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;

Intrinsics camera() { return test::centredCamera(160, 120, 140); }

struct Scene : test::RoomScene {
  explicit Scene(const gpu::Context& ctx) : RoomScene(ctx, camera(), test::trackingRoom()) {}
};

constexpr int kFrames = 10;

// A slow pan: 8 mm and 0.4 degrees per frame, world = the first camera.
Eigen::Isometry3d truePose(int k) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.4 * k * M_PI / 180.0, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  T.translation() << 0.008 * k, -0.002 * k, 0.003 * k;
  return T;
}

// A pose `m` metres and `deg` degrees off `T`, in a random direction about a random axis.
Eigen::Isometry3d jittered(const Eigen::Isometry3d& T, double m, double deg, std::mt19937& rng) {
  std::normal_distribution<double> n;
  const Eigen::Vector3d dir = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  Eigen::Isometry3d d = Eigen::Isometry3d::Identity();
  d.linear() = Eigen::AngleAxisd(deg * M_PI / 180.0, axis).toRotationMatrix();
  d.translation() = m * dir;
  return T * d;
}

double errorM(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) { return (a.inverse() * b).translation().norm(); }
double errorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd((a.inverse() * b).linear()).angle() * 180.0 / M_PI;
}

class RefinePoses : public test::GpuTest {
 protected:
  // The map of kFrames frames fused at their true poses (no tracking): a map in the true world,
  // so that a refined pose can be held against the truth.
  SurfelMap fuseMap(Scene& scene) {
    test::FusionStages stages(ctx(), fusion::FusionConfig{}, camera(), 400000);
    fusion::PreprocessedFrame frame(ctx(), camera());
    fusion::ModelPrediction index(ctx(), camera());
    for (int k = 0; k < kFrames; ++k) {
      stages.preprocessor.run(scene.frame(truePose(k), k), frame);
      stages.predictor.run(stages.surfels, truePose(k), uint32_t(k), 0.0f, index,
                           fusion::ModelPredictor::Filter::Active, fusion::ModelPredictor::Maps::IndexOnly);
      stages.fuser.run(frame, truePose(k), uint32_t(k), index, stages.surfels);
    }
    std::vector<fusion::layout::Surfel> raw(stages.surfels.count);
    stages.surfels.map().downloadBytes(raw.data(), raw.size() * sizeof(fusion::layout::Surfel));
    SurfelMap map;
    for (const fusion::layout::Surfel& s : raw) {
      const fusion::SurfelValues v = fusion::decodeSurfel(s);
      map.surfels.push_back({v.position, v.normal,
                             {uint8_t(v.color & 0xff), uint8_t((v.color >> 8) & 0xff), uint8_t((v.color >> 16) & 0xff)},
                             v.radius, v.confidence, v.init_time, v.last_seen});
    }
    return map;
  }
};

TEST_F(RefinePoses, TakesOutAnInjectedPerFrameJitter) {
  Scene scene(ctx());
  const SurfelMap map = fuseMap(scene);
  const fusion::PoseRefiner refiner(ctx(), fusion::FusionConfig{}, camera(), map);
  std::mt19937 rng(7);
  double before_m = 0, after_m = 0, before_deg = 0, after_deg = 0;
  for (int k = 0; k < kFrames; ++k) {
    const Eigen::Isometry3d T_true = truePose(k), T_start = jittered(T_true, 0.004, 0.3, rng);
    const fusion::PoseRefinement r = refiner.run(scene.frame(T_true, k), T_start);
    ASSERT_TRUE(r.refined) << "frame " << k << ": " << r.kept_reason;
    before_m += errorM(T_true, T_start) / kFrames, after_m += errorM(T_true, r.T_world_camera) / kFrames;
    before_deg += errorDeg(T_true, T_start) / kFrames, after_deg += errorDeg(T_true, r.T_world_camera) / kFrames;
    EXPECT_NEAR(r.correction_m, errorM(T_start, r.T_world_camera), 1e-9);
  }
  std::printf("injected jitter %.2f mm / %.3f deg per frame, refined %.2f mm / %.3f deg (mean over %d frames)\n",
              1e3 * before_m, before_deg, 1e3 * after_m, after_deg, kFrames);
  // 1 mm is 0.07 pixels on the wall 2 m away at this resolution.
  EXPECT_LT(after_m, 1.2e-3) << "the refined poses stay millimetres off";
  EXPECT_LT(after_deg, 0.06);
}

TEST_F(RefinePoses, AFrameThatFailsTheGatesKeepsItsPose) {
  Scene scene(ctx());
  const fusion::PoseRefiner refiner(ctx(), fusion::FusionConfig{}, camera(), fuseMap(scene));
  // A wall 0.5 m in front of the camera, nowhere near the map's surfaces: too few ICP inliers.
  Frame f = scene.frame(truePose(3), 3);
  for (float& d : f.depth.data) d = 0.5f;
  std::mt19937 rng(3);
  const Eigen::Isometry3d T_start = jittered(truePose(3), 0.004, 0.3, rng);
  const fusion::PoseRefinement r = refiner.run(f, T_start);
  EXPECT_FALSE(r.refined);
  EXPECT_FALSE(r.kept_reason.empty());
  EXPECT_TRUE(r.T_world_camera.isApprox(T_start, 0.0)) << "a kept pose is the fused one, bit for bit";
  EXPECT_EQ(r.correction_m, 0.0);

  Frame small = scene.frame(truePose(3), 3);
  small.depth = ImageF32(80, 60);
  EXPECT_THROW(refiner.run(small, T_start), Error) << "a frame of another size than the map's camera";
  EXPECT_THROW(fusion::PoseRefiner(ctx(), fusion::FusionConfig{}, camera(), SurfelMap{}), Error) << "an empty map";
}

// The job: refined poses in trajectory.txt, the refinement's cells in fusion_log.csv, the
// frames that failed counted and kept.
TEST_F(RefinePoses, TheFuseJobWritesRefinedPosesAndCountsTheKeptOnes) {
  Scene scene(ctx());
  const fs::path dir = test::freshOutputDir("refine_poses_job");
  CameraModel cam;
  cam.intrinsics = camera();
  {
    io::FolderWriter writer((dir / "log").string(), cam);
    for (int k = 0; k < kFrames; ++k) {
      Frame f = scene.frame(truePose(k), k);
      f.timestamp = k / 30.0;
      if (k == kFrames - 1)  // a last frame without depth: lost in fusion, not refined
        for (float& d : f.depth.data) d = 0.0f;
      writer.write(f);
    }
    writer.close();
  }
  fusion::FuseJobOptions o;
  o.log = (dir / "log").string();
  o.config.loop_closure = false;
  o.scene = (dir / "plain").string();
  const fusion::FuseResult plain = fusion::fuseLog(ctx(), o);
  EXPECT_FALSE(plain.refined_poses);
  o.scene = (dir / "refined").string();
  o.refine_poses = true;
  const fusion::FuseResult refined = fusion::fuseLog(ctx(), o);
  ASSERT_TRUE(refined.refined_poses);
  EXPECT_EQ(refined.lost, 1);
  EXPECT_EQ(refined.refined + refined.refine_kept, size_t(kFrames - 1)) << "every fused frame, not the lost one";
  EXPECT_EQ(refined.refined, size_t(kFrames - 1));
  EXPECT_GT(refined.refine_ms_per_frame, 0.0);

  const Trajectory a = io::readTrajectory((dir / "plain" / "trajectory.txt").string());
  const Trajectory b = io::readTrajectory((dir / "refined" / "trajectory.txt").string());
  ASSERT_EQ(a.size(), size_t(kFrames));
  ASSERT_EQ(b.size(), size_t(kFrames));
  double moved_m = 0;
  for (int k = 0; k < kFrames; ++k)
    moved_m = std::max(moved_m, errorM(a.poses[k].T_world_camera, b.poses[k].T_world_camera));
  EXPECT_GT(moved_m, 0.0) << "trajectory.txt holds the refined poses";
  EXPECT_LT(moved_m, 0.005);
  EXPECT_TRUE(a.poses.back().T_world_camera.isApprox(b.poses.back().T_world_camera, 1e-9))
      << "the lost frame keeps its pose";

  std::ifstream csv(dir / "refined" / "fusion_log.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_NE(header.find(",refine,refine_mm,refine_deg"), std::string::npos) << header;
  int refined_rows = 0, blank_rows = 0;
  while (std::getline(csv, line)) {
    refined_rows += line.find(",refined,") != std::string::npos;
    blank_rows += line.size() >= 3 && line.compare(line.size() - 3, 3, ",,,") == 0;
  }
  EXPECT_EQ(refined_rows, kFrames - 1);
  EXPECT_EQ(blank_rows, 1) << "the lost frame's refinement cells are empty";
}

}  // namespace
}  // namespace vklabel
