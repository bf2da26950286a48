// The tracker's GPU passes (track_terms.comp, track_solve.comp) against their CPU references,
// and the photometric term doing what ICP cannot: tracking a slide along a textured wall.
#include <gtest/gtest.h>

#include <limits>

#include "core/fusion/fuse.h"
#include "core/fusion/predict.h"
#include "core/fusion/preprocess.h"
#include "core/fusion/track.h"
#include "core/fusion/reference/tracking_reference.h"
#include "core/render/shaded_renderer.h"
#include "core/synth/synth.h"
#include "tests/fusion/stage_fixtures.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"
#include "tests/support/raycast.h"

namespace vklabel {
namespace {

using TrackingTest = test::GpuTest;
using fusion::FusionConfig;

Intrinsics camera() { return test::centredCamera(160, 120, 140); }

struct Scene : test::RoomScene {
  Scene(const gpu::Context& ctx, bool wall_only) : RoomScene(ctx, camera(), test::trackingRoom(wall_only)) {}
};

Eigen::Isometry3d shifted(double tx, double ty, double rz_deg) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(rz_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() << tx, ty, 0.0;
  return T;
}

// Frame 0 fused at the identity and predicted there; frame 1 preprocessed: the tracker's inputs.
struct Rig : test::FusionStages {
  fusion::PreprocessedFrame f0, f1;
  fusion::ModelPrediction model;

  Rig(const gpu::Context& ctx, Scene& scene, const Eigen::Isometry3d& T1, const FusionConfig& c = {})
      : FusionStages(ctx, c, camera(), 200000), f0(ctx, camera()), f1(ctx, camera()), model(ctx, camera()) {
    preprocessor.run(scene.frame(Eigen::Isometry3d::Identity(), 0), f0);
    predictor.run(surfels, Eigen::Isometry3d::Identity(), 0, 0.0f, model);
    fuser.run(f0, Eigen::Isometry3d::Identity(), 0, model, surfels);
    predictor.run(surfels, Eigen::Isometry3d::Identity(), 1, 0.0f, model);
    preprocessor.run(scene.frame(T1, 1), f1);
  }
  fusion::TrackingMaps maps(int level) const {
    fusion::TrackingMaps m;
    m.K = f1.K[level];
    m.level = level;
    m.cur_vertex = f1.vertex[level].download();
    m.cur_normal = f1.normal[level].download();
    m.cur_intensity = f1.intensity.level[level].download();
    m.model_vertex = model.vertex[level].download();
    m.model_normal = model.normal[level].download();
    m.model_intensity = model.intensity[level].download();
    return m;
  }
};

void expectSystemsNear(const kernels::NormalEquations& gpu, const kernels::NormalEquations& cpu) {
  // Float sums over thousands of rows against double: relative to the largest entry.
  const double scale = cpu.JtJ.cwiseAbs().maxCoeff();
  EXPECT_LT((gpu.JtJ - cpu.JtJ).cwiseAbs().maxCoeff(), 2e-3 * scale) << "GPU\n" << gpu.JtJ << "\nCPU\n" << cpu.JtJ;
  const double bscale = cpu.Jtr.cwiseAbs().maxCoeff() + 1e-3 * scale * 1e-3;
  EXPECT_LT((gpu.Jtr - cpu.Jtr).cwiseAbs().maxCoeff(), 5e-3 * bscale) << gpu.Jtr.transpose() << "\n" << cpu.Jtr.transpose();
  // The first step samples exactly on the pixel grid, so float rounding decides a few border
  // and rounding cases differently from double.
  EXPECT_NEAR(double(gpu.count), double(cpu.count), 2.0 + 5e-3 * cpu.count);
  EXPECT_NEAR(double(gpu.secondary_count), double(cpu.secondary_count), 2.0 + 5e-3 * cpu.secondary_count);
  EXPECT_NEAR(gpu.weighted_residual_sq, cpu.weighted_residual_sq, 5e-3 * cpu.weighted_residual_sq + 1e-12);
  EXPECT_NEAR(gpu.secondary_residual_sq, cpu.secondary_residual_sq, 5e-3 * cpu.secondary_residual_sq + 1e-12);
}

TEST_F(TrackingTest, OneStepMatchesTheCpuReferenceOnEveryLevel) {
  Scene scene(ctx(), false);
  const Eigen::Isometry3d T1 = shifted(0.01, -0.005, 0.5);
  // Both pipeline variants: with the photometric term and ICP only (a specialization constant);
  // then level 0 with its ICP rows on the checkerboard, with both.
  for (int run = 0; run < 8; ++run) {
    const float rgb_weight = run < 3 || run == 6 ? 0.1f : 0.0f;
    const int level = run < 6 ? run % 3 : 0;
    const bool checker = run >= 6;
    FusionConfig c;
    c.icp_checkerboard_min_pixels = checker ? 0 : std::numeric_limits<int>::max();
    c.icp_iterations = {0, 0, 0};
    c.icp_iterations[size_t(level)] = 1;
    c.rgb_weight = rgb_weight;  // 0.1: both terms matter in the comparison
    c.lost_min_inlier_fraction = 0.0f;  // a coarse level alone has few inliers
    Rig rig(ctx(), scene, T1, c);
    fusion::Tracker tracker(ctx(), c);
    // Off the identity, so the predicted surfels (created on frame 0's pixel rays) do not project
    // exactly onto pixel centres and half-pixels, where float and double round differently.
    const Eigen::Isometry3d T0 = shifted(0.0013, 0.0007, 0.03);
    const fusion::TrackingResult res = tracker.run(rig.f1, rig.model, T0);
    const auto cpu = fusion::trackingSystemReference(rig.maps(level), T0,
                                                     Eigen::Isometry3d::Identity(), c, c.rgb_weight);
    SCOPED_TRACE("level " + std::to_string(level) + ", rgb_weight " + std::to_string(rgb_weight) +
                 (checker ? ", ICP on the checkerboard" : ""));
    ASSERT_GT(cpu.count, 100u);
    if (rgb_weight > 0.0f)
      ASSERT_GT(cpu.secondary_count, 100u);
    else
      ASSERT_EQ(res.system.secondary_count, 0u);
    expectSystemsNear(res.system, cpu);
    // The solve, on the GPU's own system (a coarse level's step is sensitive to the sums).
    Eigen::Isometry3d T_cpu = T0;
    ASSERT_TRUE(fusion::applyTrackingStep(res.system, T_cpu));
    EXPECT_LT((res.T_world_camera.translation() - T_cpu.translation()).norm(), 5e-5);
    EXPECT_LT(Eigen::AngleAxisd(res.T_world_camera.linear().transpose() * T_cpu.linear()).angle(), 1e-4);
  }
}

TEST_F(TrackingTest, ConvergedLevelStopsAndTheNextLevelRuns) {
  // Tracking the same frame: the first step is (near) zero, so each level stops after it; the
  // step counts per level show the skip flag is cleared between levels.
  Scene scene(ctx(), false);
  FusionConfig c;
  c.icp_min_step = 1.0f;  // every step counts as converged
  Rig rig(ctx(), scene, Eigen::Isometry3d::Identity(), c);
  fusion::Tracker tracker(ctx(), c);
  const auto res = tracker.run(rig.f1, rig.model, Eigen::Isometry3d::Identity());
  EXPECT_FALSE(res.lost) << res.lost_reason;
  // Not exactly zero: the map holds raw depth, tracking uses filtered depth (1.5 mm with the
  // default noise weights).
  EXPECT_LT(res.T_world_camera.translation().norm(), 2e-3);
  // The finest level's system is what the result reports.
  EXPECT_GT(res.inliers, uint64_t(0.5 * 160 * 120));
  // One step per level, each level's first.
  EXPECT_EQ(res.steps, (std::array<uint32_t, 3>{1, 1, 1}));
  // Without a stop step every iteration applies its step.
  FusionConfig all = c;
  all.icp_min_step = 0.0f;
  const auto every = fusion::Tracker(ctx(), all).run(rig.f1, rig.model, Eigen::Isometry3d::Identity());
  EXPECT_EQ(every.steps, (std::array<uint32_t, 3>{uint32_t(all.icp_iterations[0]), uint32_t(all.icp_iterations[1]),
                                                  uint32_t(all.icp_iterations[2])}));
}

TEST_F(TrackingTest, PhotometricTermTracksASlideAlongATexturedWall) {
  // A flat wall constrains only depth, tilt and pan: ICP alone cannot see a slide along it
  // (its system is rank-deficient and the frame is reported lost), the photometric term can.
  Scene scene(ctx(), true);
  const Eigen::Isometry3d truth = shifted(0.02, 0.01, 1.0);
  {
    FusionConfig icp_only;
    icp_only.rgb_weight = 0.0f;
    Rig rig(ctx(), scene, truth, icp_only);
    const auto res = fusion::Tracker(ctx(), icp_only).run(rig.f1, rig.model, Eigen::Isometry3d::Identity());
    EXPECT_TRUE(res.lost || (res.T_world_camera.translation() - truth.translation()).norm() > 0.005)
        << "ICP alone should not recover a slide along a plane";
  }
  FusionConfig joint;
  Rig rig(ctx(), scene, truth, joint);
  const auto res = fusion::Tracker(ctx(), joint).run(rig.f1, rig.model, Eigen::Isometry3d::Identity());
  EXPECT_GT(res.photometric_terms, 1000u);
  EXPECT_LT((res.T_world_camera.translation() - truth.translation()).norm(), 2e-3) << res.T_world_camera.matrix();
  EXPECT_LT(Eigen::AngleAxisd(res.T_world_camera.linear().transpose() * truth.linear()).angle() * 180 / M_PI, 0.2);
}

}  // namespace
}  // namespace vklabel
