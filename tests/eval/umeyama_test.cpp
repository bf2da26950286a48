// Horn/Umeyama alignment: exact recovery without noise, optimality with noise, proper rotations.
#include <gtest/gtest.h>

#include <random>

#include "core/eval/trajectory_metrics.h"
#include "core/eval/umeyama.h"
#include "core/types/error.h"

using namespace vklabel;

namespace {

std::vector<Eigen::Vector3d> randomPoints(std::mt19937& rng, size_t n) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<Eigen::Vector3d> p(n);
  for (auto& x : p) x = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return p;
}

double cost(const eval::Similarity& a, const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& y) {
  double c = 0.0;
  for (size_t i = 0; i < x.size(); ++i) c += (y[i] - a.apply(x[i])).squaredNorm();
  return c;
}

Eigen::Matrix3d smallRotation(std::mt19937& rng, double angle) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::AngleAxisd(angle, Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized()).toRotationMatrix();
}

}  // namespace

TEST(Umeyama, RecoversRigidTransformExactly) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3d R = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    const Eigen::Vector3d t = 10.0 * Eigen::Vector3d::Random();
    const auto x = randomPoints(rng, 3 + size_t(trial) * 5);
    std::vector<Eigen::Vector3d> y;
    for (const auto& p : x) y.push_back(R * p + t);
    const eval::Similarity a = eval::alignUmeyama(x, y);
    EXPECT_LE((a.R - R).cwiseAbs().maxCoeff(), 1e-12) << "trial " << trial;
    EXPECT_LE((a.t - t).cwiseAbs().maxCoeff(), 1e-11) << "trial " << trial;
    EXPECT_EQ(a.scale, 1.0);
  }
}

TEST(Umeyama, RecoversSimilarityWithScale) {
  std::mt19937 rng(2);
  const Eigen::Matrix3d R = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
  const Eigen::Vector3d t(0.5, -3.0, 2.0);
  const auto x = randomPoints(rng, 30);
  std::vector<Eigen::Vector3d> y;
  for (const auto& p : x) y.push_back(2.5 * (R * p) + t);
  const eval::Similarity a = eval::alignUmeyama(x, y, true);
  EXPECT_NEAR(a.scale, 2.5, 1e-12);
  EXPECT_LE((a.R - R).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE((a.t - t).cwiseAbs().maxCoeff(), 1e-11);
}

TEST(Umeyama, OptimalUnderNoise) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  const Eigen::Matrix3d R = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
  const auto x = randomPoints(rng, 40);
  std::vector<Eigen::Vector3d> y;
  for (const auto& p : x)
    y.push_back(R * p + Eigen::Vector3d(1, 2, 3) + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  for (bool with_scale : {false, true}) {
    const eval::Similarity best = eval::alignUmeyama(x, y, with_scale);
    const double c0 = cost(best, x, y);
    EXPECT_GT(c0, 0.0);
    const int kinds = with_scale ? 3 : 2;  // the rigid fit keeps scale 1 by definition
    for (int k = 0; k < 200; ++k) {
      const double step = 1e-4 * double(1 << (k % 10));  // 1e-4 .. 5e-2
      eval::Similarity p = best;
      switch (k % kinds) {
        case 0: p.R = smallRotation(rng, step) * p.R; break;
        case 1: p.t += step * Eigen::Vector3d::Random(); break;
        case 2: p.scale *= 1.0 + (k % 2 ? step : -step); break;
      }
      EXPECT_GE(cost(p, x, y), c0) << "perturbation " << k << " lowered the cost";
    }
  }
}

TEST(Umeyama, NeverAReflection) {
  // y is x mirrored: the best proper rotation, not the reflection, must come out.
  std::mt19937 rng(4);
  const auto x = randomPoints(rng, 25);
  std::vector<Eigen::Vector3d> y;
  for (const auto& p : x) y.push_back(Eigen::Vector3d(-p.x(), p.y(), p.z()));
  const eval::Similarity a = eval::alignUmeyama(x, y);
  EXPECT_NEAR(a.R.determinant(), 1.0, 1e-12);
  EXPECT_LE((a.R.transpose() * a.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  // Still a minimum among proper rotations.
  const double c0 = cost(a, x, y);
  for (int k = 0; k < 50; ++k) {
    eval::Similarity p = a;
    p.R = smallRotation(rng, 0.01) * p.R;
    EXPECT_GE(cost(p, x, y), c0);
  }
}

TEST(Umeyama, RejectsTooFewPoints) {
  EXPECT_THROW(eval::alignUmeyama({Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()},
                                  {Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()}),
               Error);
  EXPECT_THROW(eval::alignUmeyama(std::vector<Eigen::Vector3d>(3, Eigen::Vector3d::Ones()),
                                  std::vector<Eigen::Vector3d>(3, Eigen::Vector3d::Zero()), true),
               Error);
}

TEST(Umeyama, RotationAngle) {
  for (double angle : {0.0, 1e-9, 1e-4, 0.5, 3.0, 3.14159}) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, Eigen::Vector3d(1, 2, -1).normalized()).toRotationMatrix();
    EXPECT_NEAR(eval::rotationAngle(R), angle, 1e-12) << angle;
  }
}
