// Acceptance: ATE and RPE on the real TUM trajectories agree with evo (github.com/MichaelGrupp/evo)
// to within 0.1 mm (and 1e-4 deg). The expected numbers were produced with evo 1.38.1 (pip) by
//   evo_ape tum GT EST -a --t_max_diff 0.02 --save_results ape.zip          (-as for --scale)
//   evo_rpe tum GT EST --delta D --delta_unit f --t_max_diff 0.02 [--all_pairs] [-r angle_deg]
//           --save_results rpe.zip
// run in ../shared/data/tum-trajectories and read from stats.json in the zip (full precision).
#include <gtest/gtest.h>

#include "core/eval/trajectory_metrics.h"
#include "core/io/trajectory_io.h"
#include "tests/support/test_support.h"

using namespace vklabel;

namespace {

constexpr double kMetreTolerance = 1e-4;   // 0.1 mm
constexpr double kDegreeTolerance = 1e-4;

struct Expected {
  double rmse, mean, median, std, min, max;
};

void expectStats(const eval::ErrorStats& s, const Expected& e, double tol, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_NEAR(s.rmse, e.rmse, tol);
  EXPECT_NEAR(s.mean, e.mean, tol);
  EXPECT_NEAR(s.median, e.median, tol);
  EXPECT_NEAR(s.std, e.std, tol);
  EXPECT_NEAR(s.min, e.min, tol);
  EXPECT_NEAR(s.max, e.max, tol);
  std::printf("%s: rmse %.9f (evo %.9f, diff %.3g m)\n", what.c_str(), s.rmse, e.rmse, s.rmse - e.rmse);
}

// Reads both trajectories; returns why the test skips when one is missing, else "".
std::string load(const std::string& gt_name, const std::string& est_name, Trajectory& gt, Trajectory& est) {
  const auto g = test::dataPath("tum-trajectories/" + gt_name);
  if (g.empty()) return test::missingDataReason("tum-trajectories/" + gt_name);
  const auto e = test::dataPath("tum-trajectories/" + est_name);
  if (e.empty()) return test::missingDataReason("tum-trajectories/" + est_name);
  gt = io::readTrajectory(g.string());
  est = io::readTrajectory(e.string());
  return {};
}

const char* kFr1Gt = "freiburg1_xyz-groundtruth.txt";
const char* kFr2Gt = "fr2_desk_groundtruth.txt";

}  // namespace

TEST(EvoAgreement, AteFr1Rgbdslam) {
  Trajectory gt, est;
  const std::string missing = load(kFr1Gt, "freiburg1_xyz-rgbdslam.txt", gt, est);
  if (!missing.empty()) GTEST_SKIP() << missing;
  const auto r = eval::computeAte(gt, est);
  EXPECT_EQ(r.pairs.size(), 786u);  // evo: "Compared 786 absolute pose pairs"
  expectStats(r.translation,
              {0.01347346776990678, 0.012029476392023605, 0.011175751133287705, 0.0060684455571804845,
               0.0009387027206617573, 0.03472720168113181},
              kMetreTolerance, "ATE fr1/xyz RGBD-SLAM");
}

TEST(EvoAgreement, AteFr1RgbdslamDrift) {
  Trajectory gt, est;
  const std::string missing = load(kFr1Gt, "freiburg1_xyz-rgbdslam_drift.txt", gt, est);
  if (!missing.empty()) GTEST_SKIP() << missing;
  const auto r = eval::computeAte(gt, est);
  EXPECT_EQ(r.pairs.size(), 786u);
  expectStats(r.translation,
              {0.013473498381254077, 0.012029494312508245, 0.011175682431570228, 0.006068477998228881,
               0.0009391776190064181, 0.03472755133532844},
              kMetreTolerance, "ATE fr1/xyz RGBD-SLAM drifted");
}

TEST(EvoAgreement, AteFr2DeskOrb) {
  Trajectory gt, est;
  const std::string missing = load(kFr2Gt, "fr2_desk_ORB.txt", gt, est);
  if (!missing.empty()) GTEST_SKIP() << missing;
  const auto r = eval::computeAte(gt, est);
  // evo compares 2225 pairs: it lets one gt pose serve two estimates across two gaps in the
  // ground truth; the TUM rule uses each pose once. The statistics still agree to ~2 um.
  EXPECT_EQ(r.pairs.size(), 2223u);
  expectStats(r.translation,
              {0.008145956633364383, 0.007516934202181176, 0.0074365747114247295, 0.0031388389051896287,
               0.000337732902269061, 0.024337839618062664},
              kMetreTolerance, "ATE fr2/desk ORB-SLAM");
}

TEST(EvoAgreement, AteWithScaleMonocular) {
  Trajectory gt, est;
  const std::string missing = load(kFr2Gt, "fr2_desk_ORB_kf_mono.txt", gt, est);
  if (!missing.empty()) GTEST_SKIP() << missing;
  const auto rigid = eval::computeAte(gt, est);
  expectStats(rigid.translation,
              {0.9488125495663361, 0.928993806724167, 0.9101943594117605, 0.19291387011490918,
               0.5457706784651127, 1.3844562290214117},
              kMetreTolerance, "ATE fr2/desk ORB mono, rigid");
  const auto sim3 = eval::computeAte(gt, est, {.max_diff = 0.02, .with_scale = true});
  EXPECT_EQ(sim3.pairs.size(), 122u);
  EXPECT_NEAR(sim3.alignment.scale, 2.2283437508638926, 1e-6);  // evo -v: "Scale correction"
  expectStats(sim3.translation,
              {0.00789978326610357, 0.007251459516963458, 0.007146047752769143, 0.0031341522817581883,
               0.001197309195762222, 0.015766449931101045},
              kMetreTolerance, "ATE fr2/desk ORB mono, Sim(3)");
}

TEST(EvoAgreement, RpeFr1RgbdslamOneFrame) {
  Trajectory gt, est;
  const std::string missing = load(kFr1Gt, "freiburg1_xyz-rgbdslam.txt", gt, est);
  if (!missing.empty()) GTEST_SKIP() << missing;
  const auto r = eval::computeRpe(gt, est);
  EXPECT_EQ(r.intervals.size(), 785u);  // evo: "Compared 785 relative pose pairs"
  expectStats(r.translation,
              {0.005759246782235049, 0.004813800440653203, 0.004140749549726593, 0.003161684490307626,
               0.00017106115346238442, 0.020865814532329767},
              kMetreTolerance, "RPE fr1/xyz RGBD-SLAM translation");
  expectStats(r.rotation_deg,
              {0.35282746125711173, 0.2999922872256235, 0.2629549723957483, 0.1857198024505672,
               0.016937143523711475, 1.6332960623334412},
              kDegreeTolerance, "RPE fr1/xyz RGBD-SLAM rotation");
}

TEST(EvoAgreement, RpeFr1RgbdslamTenFrames) {
  Trajectory gt, est;
  const std::string missing = load(kFr1Gt, "freiburg1_xyz-rgbdslam.txt", gt, est);
  if (!missing.empty()) GTEST_SKIP() << missing;
  // Every (i, i + 10): evo needs --all_pairs for that (without it, it steps i by 10).
  const auto r = eval::computeRpe(gt, est, {.delta = 10});
  EXPECT_EQ(r.intervals.size(), 776u);
  expectStats(r.translation,
              {0.014045924269966146, 0.012032319416527397, 0.0109272257545379, 0.007246466591124386,
               0.0003677461322003541, 0.048023289418413516},
              kMetreTolerance, "RPE 10 frames translation");
  expectStats(r.rotation_deg,
              {0.6758289634889334, 0.5908290933289644, 0.5367827459581853, 0.3281246262727015,
               0.049079338508366585, 1.7221765649076803},
              kDegreeTolerance, "RPE 10 frames rotation");
}

TEST(EvoAgreement, RpeFr1RgbdslamDrift) {
  Trajectory gt, est;
  const std::string missing = load(kFr1Gt, "freiburg1_xyz-rgbdslam_drift.txt", gt, est);
  if (!missing.empty()) GTEST_SKIP() << missing;
  const auto r = eval::computeRpe(gt, est);
  EXPECT_EQ(r.intervals.size(), 785u);
  expectStats(r.translation,
              {0.005759254732916492, 0.004813802614454107, 0.004140564689619693, 0.003161695663357847,
               0.00017125804264383362, 0.02086516592512568},
              kMetreTolerance, "RPE drifted translation");
  expectStats(r.rotation_deg,
              {0.35282778585557356, 0.2999940737192068, 0.2629055816829232, 0.18571753338094277,
               0.016909563098493192, 1.633283747382837},
              kDegreeTolerance, "RPE drifted rotation");
}

TEST(EvoAgreement, RpeFr2DeskOrb) {
  Trajectory gt, est;
  const std::string missing = load(kFr2Gt, "fr2_desk_ORB.txt", gt, est);
  if (!missing.empty()) GTEST_SKIP() << missing;
  const auto r = eval::computeRpe(gt, est);
  // Here the association matters: evo_rpe's own (2224 intervals) gives translation rmse
  // 0.0035975930748651116 m and rotation rmse 0.2866180875521185 deg, because two of its
  // intervals span a ground-truth gap with one gt pose used twice. The expected values are evo
  // 1.38.1's metrics.RPE run on the pairs of the TUM rule (script in docs/evaluation.md).
  EXPECT_EQ(r.intervals.size(), 2222u);
  expectStats(r.translation,
              {0.0035817941242797815, 0.0030946555527353167, 0.0027844193206944968, 0.0018034290001687442,
               0.0001319690055884261, 0.02068629702596434},
              kMetreTolerance, "RPE fr2/desk ORB translation");
  expectStats(r.rotation_deg,
              {0.2864730088248313, 0.23390568647626506, 0.19052422688695542, 0.16539321213163216,
               0.0060389459196583985, 1.2614736105089601},
              kDegreeTolerance, "RPE fr2/desk ORB rotation");
}

// Sanity on a synthetic case: an estimate that is the ground truth seen from another world frame
// has zero ATE (after alignment) and zero RPE.
TEST(Metrics, ZeroErrorForRigidlyMovedCopy) {
  Trajectory gt, est;
  Eigen::Isometry3d A = Eigen::Isometry3d::Identity();
  A.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  A.translation() = Eigen::Vector3d(3, -1, 2);
  for (int k = 0; k < 100; ++k) {
    StampedPose p;
    p.timestamp = 0.01 * k;
    p.T_world_camera.linear() = Eigen::AngleAxisd(0.05 * k, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p.T_world_camera.translation() = Eigen::Vector3d(std::cos(0.1 * k), std::sin(0.1 * k), 0.01 * k);
    gt.poses.push_back(p);
    p.timestamp += 0.003;
    p.T_world_camera = A * p.T_world_camera;
    est.poses.push_back(p);
  }
  const auto ate = eval::computeAte(gt, est);
  EXPECT_EQ(ate.pairs.size(), 100u);
  EXPECT_LT(ate.translation.max, 1e-12);
  const auto rpe = eval::computeRpe(gt, est);
  EXPECT_LT(rpe.translation.max, 1e-12);
  EXPECT_LT(rpe.rotation_deg.max, 1e-9);
}

TEST(Metrics, RpeSecondsPicksClosestAndDropsTheEnd) {
  // 11 poses 0.125 s apart, delta 0.3 s: the closest pose to t_i + 0.3 is i + 2 (0.05 s off,
  // i + 3 is 0.075 s off). Intervals that would end on the last pose (i = 8, 9, 10) are dropped,
  // as TUM's evaluate_rpe.py does.
  Trajectory gt;
  for (int k = 0; k <= 10; ++k) {
    StampedPose p;
    p.timestamp = 0.125 * k;
    gt.poses.push_back(p);
  }
  const auto r = eval::computeRpe(gt, gt, {.delta = 0.3, .unit = eval::DeltaUnit::Seconds});
  ASSERT_EQ(r.intervals.size(), 8u);
  for (size_t k = 0; k < r.intervals.size(); ++k) {
    EXPECT_EQ(r.intervals[k].first, k);
    EXPECT_EQ(r.intervals[k].second, k + 2);
  }
}
