// Pose errors against cases worked out by hand from bop_toolkit's definitions
// (bop_toolkit_lib/pose_error.py, misc.get_symmetry_transformations, visibility.py).
#include "core/eval/pose_errors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/types/error.h"

namespace vklabel::eval {
namespace {

constexpr double kTol = 1e-9;

Eigen::Isometry3d translation(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

Eigen::Isometry3d rotation(double angle, const Eigen::Vector3d& axis) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  return T;
}

const std::vector<Eigen::Vector3d> kTriangle = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
const std::vector<Eigen::Vector3d> kCross = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};

TEST(PoseErrors, AddIsTheMeanPointDistance) {
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  EXPECT_NEAR(add(translation(0.003, 0.004, 0), I, kTriangle), 0.005, kTol);
  // 90 degrees about z: (1,0,0) and (0,1,0) each move by sqrt(2), the origin stays.
  EXPECT_NEAR(add(rotation(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()), I, kTriangle), 2 * std::sqrt(2.0) / 3,
              kTol);
}

TEST(PoseErrors, AddSTakesTheNearestEstimatedPoint) {
  // Estimated points (0,0,0), (0,1,0), (-1,0,0); nearest to the true ones: 0, 1, 0.
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  EXPECT_NEAR(addS(rotation(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()), I, kTriangle), 1.0 / 3, kTol);
  EXPECT_NEAR(addS(I, I, kTriangle), 0.0, kTol);
}

TEST(PoseErrors, MssdIsTheWorstPointOfTheBestSymmetry) {
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d half_turn = rotation(std::numbers::pi, Eigen::Vector3d::UnitZ());
  // Without symmetries every point of the cross lands on its opposite: 2 away.
  EXPECT_NEAR(mssd(half_turn, I, kCross, symmetryTransforms({})), 2.0, kTol);
  ObjectSymmetries syms;
  syms.discrete.push_back(half_turn);
  EXPECT_NEAR(mssd(half_turn, I, kCross, symmetryTransforms(syms)), 0.0, kTol);
  // A translation is not hidden by a rotation symmetry.
  EXPECT_NEAR(mssd(translation(0, 0, 0.01) * half_turn, I, kCross, symmetryTransforms(syms)), 0.01, kTol);
}

TEST(PoseErrors, ContinuousSymmetryIsSampledAsBopSamplesIt) {
  ObjectSymmetries syms;
  syms.continuous.push_back({Eigen::Vector3d(0, 0, 2), Eigen::Vector3d::Zero()});
  const std::vector<Eigen::Isometry3d> T = symmetryTransforms(syms, 0.01);
  // ceil(pi / 0.01) = 315 rotations, 2 pi / 315 apart.
  ASSERT_EQ(T.size(), 315u);
  const double step = 2 * std::numbers::pi / 315;
  // 1 rad about the axis: the nearest sample is 50 steps; the points at radius 1 are off by the
  // chord of the remaining angle.
  const double rest = std::abs(1.0 - 50 * step);
  EXPECT_NEAR(mssd(rotation(1.0, Eigen::Vector3d::UnitZ()), Eigen::Isometry3d::Identity(), kCross, T),
              2 * std::sin(rest / 2), kTol);
  // With a discrete symmetry as well: each discrete one composed with every continuous one.
  syms.discrete.push_back(rotation(std::numbers::pi, Eigen::Vector3d::UnitX()));
  EXPECT_EQ(symmetryTransforms(syms, 0.01).size(), 630u);
}

TEST(PoseErrors, ContinuousSymmetryAboutAnOffsetAxis) {
  // The axis through (1, 0, 0) along z: a point on it never moves, and t = -R offset + offset.
  ObjectSymmetries syms;
  syms.continuous.push_back({Eigen::Vector3d::UnitZ(), Eigen::Vector3d(1, 0, 0)});
  const std::vector<Eigen::Isometry3d> T = symmetryTransforms(syms, 0.5);  // ceil(pi / 0.5) = 7
  ASSERT_EQ(T.size(), 7u);
  for (const Eigen::Isometry3d& S : T) EXPECT_NEAR((S * Eigen::Vector3d(1, 0, 5) - Eigen::Vector3d(1, 0, 5)).norm(), 0, kTol);
  const Eigen::Isometry3d& S1 = T[1];  // 2 pi / 7 about the axis
  const Eigen::Matrix3d R = Eigen::AngleAxisd(2 * std::numbers::pi / 7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR((S1.translation() - (Eigen::Vector3d(1, 0, 0) - R * Eigen::Vector3d(1, 0, 0))).norm(), 0, kTol);
}

TEST(PoseErrors, MspdIsTheWorstProjectionOfTheBestSymmetry) {
  Intrinsics K;
  K.fx = K.fy = 500;
  K.cx = 320;
  K.cy = 240;
  const std::vector<Eigen::Vector3d> points = {{0, 0, 1}, {0, 0, 2}};
  // 1 cm sideways: 5 px at 1 m, 2.5 px at 2 m.
  EXPECT_NEAR(mspd(translation(0.01, 0, 0), Eigen::Isometry3d::Identity(), K, points, symmetryTransforms({})), 5.0,
              kTol);
}

TEST(PoseErrors, RotationAndTranslationErrors) {
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  EXPECT_NEAR(rotationErrorDeg(rotation(std::numbers::pi / 6, Eigen::Vector3d::UnitX()), I), 30.0, kTol);
  EXPECT_NEAR(rotationErrorDeg(rotation(1e-6, Eigen::Vector3d::UnitY()), I), 1e-6 * 180 / std::numbers::pi, 1e-12);
  EXPECT_NEAR(translationError(translation(0.3, 0, 0.4), I), 0.5, kTol);
}

// A 2x2 image with fx = fy = 100 and the principal point between the pixels: every pixel's ray
// has the same length factor f = sqrt(1 + 2 * 0.005^2) from depth to distance.
struct VsdCase {
  Intrinsics K;
  ImageF32 test{2, 2}, gt{2, 2}, est{2, 2};
  double f = std::sqrt(1 + 2 * 0.005 * 0.005);
  VsdCase() {
    K.width = K.height = 2;
    K.fx = K.fy = 100;
    K.cx = K.cy = 0.5;
    test.data = {1.0f, 1.0f, 0.0f, 2.0f};
    gt.data = {1.0f, 1.01f, 1.0f, 0.0f};
    est.data = {1.004f, 0.0f, 1.02f, 3.0f};
  }
};

TEST(PoseErrors, VsdStepCostByHand) {
  // Pixel 0: both visible, 4 mm apart. Pixel 1: only the truth (the estimate has no surface).
  // Pixel 2: the test has no depth, so both are visible, 2 cm apart. Pixel 3: the estimate is
  // 1 m behind the test surface, the truth has none: outside the union. Union 3, intersection 2.
  const VsdCase c;
  VsdOptions o;
  o.normalized_by_diameter = false;
  o.taus = {0.01, 0.03};
  const std::vector<double> e = vsd(c.est, c.gt, c.test, c.K, o);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_NEAR(e[0], 2.0 / 3, kTol);  // the 2 cm pixel fails tau = 1 cm, plus the one-sided pixel
  EXPECT_NEAR(e[1], 1.0 / 3, kTol);
  // Normalised by a 10 cm diameter the distances are 0.04 and 0.2 diameters.
  o.normalized_by_diameter = true;
  o.diameter = 0.1;
  o.taus = {0.1};
  EXPECT_NEAR(vsd(c.est, c.gt, c.test, c.K, o)[0], 2.0 / 3, kTol);
}

TEST(PoseErrors, VsdTruncatedLinearCostByHand) {
  const VsdCase c;
  VsdOptions o;
  o.normalized_by_diameter = false;
  o.taus = {0.03};
  o.cost = VsdOptions::Cost::TruncatedLinear;
  const double d0 = (double(1.004f) - 1.0) * c.f, d2 = (double(1.02f) - 1.0) * c.f;
  EXPECT_NEAR(vsd(c.est, c.gt, c.test, c.K, o)[0], (d0 / 0.03 + d2 / 0.03 + 1.0) / 3, kTol);
}

TEST(PoseErrors, VsdOfNothingVisibleIsOne) {
  VsdCase c;
  c.gt.data = {0, 0, 0, 0};
  c.est.data = {0, 0, 0, 0};
  VsdOptions o;
  o.normalized_by_diameter = false;
  o.taus = {0.02, 0.05};
  EXPECT_EQ(vsd(c.est, c.gt, c.test, c.K, o), (std::vector<double>{1.0, 1.0}));
}

TEST(PoseErrors, BadInputIsAClearError) {
  const VsdCase c;
  VsdOptions o;  // normalised, but no diameter
  EXPECT_THROW(vsd(c.est, c.gt, c.test, c.K, o), Error);
  EXPECT_THROW(vsd(ImageF32(3, 2), c.gt, c.test, c.K, {.normalized_by_diameter = false}), Error);
  EXPECT_THROW(add(Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity(), {}), Error);
  EXPECT_THROW(symmetryTransforms({}, 0), Error);
}

}  // namespace
}  // namespace vklabel::eval
