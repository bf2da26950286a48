// The fusion engine on synthetic geometry rendered by the shaded renderer (exact depth):
// perturb-and-recover for tracking, a static scene converging to the true surface, and the
// map staying bounded when nothing new is seen.
#include <gtest/gtest.h>

#include <random>

#include "core/eval/trajectory_metrics.h"
#include "core/fusion/fusion_engine.h"
#include "core/io/frame_ops.h"
#include "core/io/frame_source.h"
#include "core/render/shaded_renderer.h"
#include "core/synth/synth.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/raycast.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

using FusionTest = test::GpuTest;

Intrinsics camera() { return test::centredCamera(160, 120, 140); }

// A room corner with boxes and a sphere: enough structure to constrain all 6 DoF.
struct TestScene {
  Mesh room = synth::makeTexturedBox({3.0f, 2.5f, 4.0f}, synth::tileTexture(64, 1), 0.5f, true);
  Mesh box = test::makeBox({0.3f, 0.2f, 0.25f});
  Mesh sphere = test::makeSphere(0.15f, 24, 48);
  std::vector<render::ShadedItem> items;
  std::unique_ptr<render::ShadedRenderer> renderer;

  explicit TestScene(const gpu::Context& ctx) : renderer(std::make_unique<render::ShadedRenderer>(ctx, camera())) {
    Eigen::Isometry3d Tr = Eigen::Isometry3d::Identity(), Tb = Tr, Ts = Tr;
    Tb.translation() << 0.3, 0.2, 1.6;
    Tb.linear() = Eigen::AngleAxisd(0.6, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
    Ts.translation() << -0.35, -0.1, 1.4;
    items = {{renderer->addMesh(room), Tr, 0}, {renderer->addMesh(box), Tb, 1}, {renderer->addMesh(sphere), Ts, 2}};
  }
  Frame frame(const Eigen::Isometry3d& T_world_camera, int index) {
    const auto f = renderer->render(T_world_camera, items);
    Frame out;
    out.index = index;
    out.timestamp = index / 30.0;
    out.depth = f.depth;
    out.color = f.rgb;
    out.intrinsics = camera();
    return out;
  }
};

Eigen::Isometry3d pose(double tx, double ty, double tz, double rx, double ry, double rz) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() << tx, ty, tz;
  return T;
}

double rotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180.0 / M_PI;
}

// `vklabel fuse --set NAME=VALUE` reaches every named member and rejects what it cannot apply.
TEST(FusionParameters, SetByNameAndRejectBadInput) {
  fusion::FusionConfig c;
  fusion::setParameter(c, "icp_huber_k=3.5");
  fusion::setParameter(c, "icp_iterations_2=7");
  fusion::setParameter(c, "active_window=150");
  fusion::setParameter(c, "deformation_w_con=50");
  EXPECT_FLOAT_EQ(c.icp_huber_k, 3.5f);
  EXPECT_EQ(c.icp_iterations[2], 7);
  EXPECT_EQ(c.active_window, 150u);
  EXPECT_DOUBLE_EQ(c.deformation.w_con, 50.0);
  EXPECT_EQ(fusion::parameterValue(c, "icp_iterations_2"), "7");
  EXPECT_EQ(fusion::parameterValue(fusion::FusionConfig{}, "confidence_threshold"), "10");
  for (const auto& name : fusion::parameterNames()) EXPECT_NO_THROW(fusion::parameterValue(c, name)) << name;
  EXPECT_THROW(fusion::setParameter(c, "no_such_thing=1"), Error);
  EXPECT_THROW(fusion::setParameter(c, "icp_huber_k"), Error);
  EXPECT_THROW(fusion::setParameter(c, "icp_huber_k=2x"), Error);
  EXPECT_THROW(fusion::setParameter(c, "active_window=-3"), Error);
  EXPECT_FLOAT_EQ(c.icp_huber_k, 3.5f);  // a rejected value leaves the member alone
}

TEST_F(FusionTest, SameViewTwiceAddsNothingAndTracksExactly) {
  TestScene scene(ctx());
  fusion::FusionEngine engine(ctx(), camera());
  const Frame f0 = scene.frame(Eigen::Isometry3d::Identity(), 0);
  const auto r0 = engine.processFrame(f0);
  Frame f1 = f0;
  f1.index = 1;
  const auto r1 = engine.processFrame(f1);
  ASSERT_EQ(r1.status, fusion::TrackingStatus::Tracked) << r1.lost_reason;
  // Residual left by the bilateral filter on curved surfaces and edges (tracking uses filtered
  // depth, the map raw depth, as ElasticFusion): below 1 mm with the Kinect's noise weights
  // (icp_sigma_b 0.0019), 1.07 mm with the default 0.006, which trusts far pixels less.
  EXPECT_LT(r1.T_world_camera.translation().norm(), 1.5e-3);
  EXPECT_LT(rotationErrorDeg(r1.T_world_camera, Eigen::Isometry3d::Identity()), 0.05);
  EXPECT_LT(r1.icp_rmse_m, 2e-3);
  EXPECT_LT(r1.added, r0.added / 20) << "the same view explains almost every pixel";
}

TEST_F(FusionTest, PerturbedPoseReturnsToTruth) {
  // Perturb and recover on every axis (BAD SLAM style): the second frame is rendered at a
  // pose offset by 2 cm or 1.5 degrees; tracking starts from the first pose.
  TestScene scene(ctx());
  const double t = 0.02, r = 1.5 * M_PI / 180.0;
  const Eigen::Isometry3d offsets[] = {pose(t, 0, 0, 0, 0, 0), pose(0, t, 0, 0, 0, 0), pose(0, 0, t, 0, 0, 0),
                                       pose(0, 0, 0, r, 0, 0), pose(0, 0, 0, 0, r, 0), pose(0, 0, 0, 0, 0, r),
                                       pose(-t, t, -t, -r, r, -r)};
  for (const auto& truth : offsets) {
    fusion::FusionEngine engine(ctx(), camera());
    engine.processFrame(scene.frame(Eigen::Isometry3d::Identity(), 0));
    const auto res = engine.processFrame(scene.frame(truth, 1));
    ASSERT_EQ(res.status, fusion::TrackingStatus::Tracked) << res.lost_reason;
    EXPECT_LT((res.T_world_camera.translation() - truth.translation()).norm(), 2e-3) << truth.matrix();
    EXPECT_LT(rotationErrorDeg(res.T_world_camera, truth), 0.2) << truth.matrix();
  }
}

TEST_F(FusionTest, StaticSceneConvergesToTheSurface) {
  // A static scene seen from N poses: stable surfels lie within 2 mm of the true surface, the
  // trajectory is recovered, and the map does not grow once everything is seen.
  TestScene scene(ctx());
  fusion::FusionEngine engine(ctx(), camera());
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 24; ++i) {
    const double s = i / 23.0;
    poses.push_back(pose(0.06 * std::sin(2 * M_PI * s), 0.03 * std::sin(4 * M_PI * s), 0.04 * s, 0.02 * std::sin(2 * M_PI * s),
                         0.03 * std::cos(2 * M_PI * s) - 0.03, 0.0));
  }
  std::vector<fusion::FrameResult> results;
  for (size_t i = 0; i < poses.size(); ++i) results.push_back(engine.processFrame(scene.frame(poses[i], int(i))));
  double max_t = 0, max_r = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    ASSERT_NE(results[i].status, fusion::TrackingStatus::Lost) << "frame " << i << ": " << results[i].lost_reason;
    max_t = std::max(max_t, (results[i].T_world_camera.translation() - poses[i].translation()).norm());
    max_r = std::max(max_r, rotationErrorDeg(results[i].T_world_camera, poses[i]));
  }
  EXPECT_LT(max_t, 3e-3);
  EXPECT_LT(max_r, 0.3);
  EXPECT_LT(results.back().added, results.front().added / 20) << "late frames see nothing new";

  // Surfel-to-surface distance: ray-cast the true surface through each stable surfel from the
  // first camera and compare depths along that ray (edges of objects excluded).
  const SurfelMap map = engine.downloadMap();
  std::vector<test::RaycastObject> objs;
  objs.push_back({&scene.room, Eigen::Isometry3d::Identity(), 1});
  objs.push_back({&scene.box, scene.items[1].T_world_object, 2});
  objs.push_back({&scene.sphere, scene.items[2].T_world_object, 3});
  const Intrinsics K = camera();
  const auto truth = test::raycast(K, objs);
  size_t checked = 0, close = 0;
  for (const auto& s : map.surfels) {
    if (s.confidence < engine.config().confidence_threshold) continue;
    const Eigen::Vector3f p = s.position;
    if (p.z() <= 0.1f) continue;
    const double u = K.fx * p.x() / p.z() + K.cx, v = K.fy * p.y() / p.z() + K.cy;
    const int ui = int(std::lround(u)), vi = int(std::lround(v));
    if (ui < 2 || vi < 2 || ui >= K.width - 2 || vi >= K.height - 2) continue;
    bool edge = false;
    for (int dv = -2; dv <= 2; ++dv)
      for (int du = -2; du <= 2; ++du) edge = edge || truth.ids.at(ui + du, vi + dv) != truth.ids.at(ui, vi);
    if (edge || truth.depth.at(ui, vi) <= 0) continue;
    // Depth of the true surface along the surfel's own ray: interpolate the ray cast.
    const int u0 = int(std::floor(u)), v0 = int(std::floor(v));
    const double fu = u - u0, fv = v - v0;
    const double z = (1 - fu) * (1 - fv) * truth.depth.at(u0, v0) + fu * (1 - fv) * truth.depth.at(u0 + 1, v0) +
                     (1 - fu) * fv * truth.depth.at(u0, v0 + 1) + fu * fv * truth.depth.at(u0 + 1, v0 + 1);
    ++checked;
    close += std::abs(z - p.z()) < 0.002;
  }
  ASSERT_GT(checked, 1000u);
  EXPECT_GT(double(close) / checked, 0.95) << close << " of " << checked << " stable surfels within 2 mm";
}

// Both ways of recording cleanup (frame_submissions 3: over the map's size; 2: over the largest
// size it can have reached, here past the capacity).
TEST_F(FusionTest, FullMapStopsAddingWithoutCrashing) {
  TestScene scene(ctx());
  for (const uint32_t submissions : {3u, 2u}) {
    fusion::FusionConfig cfg;
    cfg.capacity = 5000;
    cfg.frame_submissions = submissions;
    fusion::FusionEngine engine(ctx(), camera(), cfg);
    const auto r0 = engine.processFrame(scene.frame(Eigen::Isometry3d::Identity(), 0));
    EXPECT_TRUE(r0.map_full) << submissions;
    EXPECT_EQ(r0.surfels, 5000u) << submissions;
    const auto r1 = engine.processFrame(scene.frame(pose(0.01, 0, 0, 0, 0, 0), 1));
    EXPECT_LE(r1.surfels, 5000u) << submissions;
    EXPECT_EQ(r1.surfels, r0.surfels + r1.added - r1.removed) << submissions;
  }
  fusion::FusionConfig bad;
  bad.frame_submissions = 1;
  EXPECT_THROW(fusion::FusionEngine(ctx(), camera(), bad), Error) << "frame_submissions 1";
}

TEST_F(FusionTest, GarbageFrameIsLostAndNotFused) {
  TestScene scene(ctx());
  fusion::FusionEngine engine(ctx(), camera());
  engine.processFrame(scene.frame(Eigen::Isometry3d::Identity(), 0));
  const uint32_t before = engine.surfelCount();
  Frame garbage = scene.frame(Eigen::Isometry3d::Identity(), 1);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> uni(0.3f, 3.0f);
  for (float& d : garbage.depth.data) d = uni(rng);
  const auto r = engine.processFrame(garbage);
  EXPECT_EQ(r.status, fusion::TrackingStatus::Lost);
  EXPECT_EQ(engine.surfelCount(), before) << "a lost frame never touches the map";
}

TEST_F(FusionTest, RealKinectSliceTracksWithinCentimetres) {
  // Real data, short and downscaled for CI (the full 500-frame figure is in
  // docs/benchmarks.md, from `vklabel fuse` + `vklabel eval ate`).
  VKLABEL_REQUIRE_DATA(dir, "7scenes-redkitchen-seq01");
  auto log = io::openLog(dir.string());
  const auto gt = log->groundTruth();
  ASSERT_TRUE(gt.has_value());
  Frame probe = log->read(0);
  const Frame small = io::downsampleFrame(probe, 2);
  fusion::FusionEngine engine(ctx(), small.intrinsics);
  Trajectory est, truth;
  for (size_t i = 0; i < 25; ++i) {
    const auto r = engine.processFrame(io::downsampleFrame(log->read(i), 2));
    ASSERT_NE(r.status, fusion::TrackingStatus::Lost) << "frame " << i << ": " << r.lost_reason;
    est.poses.push_back({r.timestamp, r.T_world_camera});
    truth.poses.push_back(gt->poses[i]);
  }
  const auto ate = eval::computeAte(truth, est, {});
  EXPECT_LT(ate.translation.rmse, 0.02) << "ATE RMSE over 25 frames";
}

}  // namespace
}  // namespace vklabel
