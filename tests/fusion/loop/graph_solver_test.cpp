// The deformation energy's solver (core/fusion/loop/graph_solver.h) on problems whose minimum is
// known: constraints that one rigid motion meets exactly are met by every node moving rigidly
// (zero cost), whatever nodes the terms join (a wide profile), and fixed nodes do not move.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Geometry>
#include <algorithm>

#include "core/fusion/loop/graph_solver.h"

namespace vklabel {
namespace {

struct RigidProblem {
  fusion::GraphTerms terms;
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
};

// 40 nodes on a curve; regularisation between time neighbours; constraints on random points,
// each on 4 distinct random nodes (any of the 40: far apart in time too), targets moved by one
// rigid motion.
RigidProblem rigidProblem(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RigidProblem p;
  p.motion.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d(u(rng), u(rng), 1).normalized()).toRotationMatrix();
  p.motion.translation() = Eigen::Vector3d(0.03, -0.02, 0.01);
  const int n = 40;
  for (int j = 0; j < n; ++j) {
    p.terms.positions.push_back(Eigen::Vector3d(0.05 * j, 0.3 * std::sin(0.2 * j), 1.0 + 0.1 * u(rng)));
    p.terms.fixed.push_back(false);
    for (int d : {-2, -1, 1, 2})
      if (j + d >= 0 && j + d < n) p.terms.regularisation.push_back({uint32_t(j), uint32_t(j + d)});
  }
  std::uniform_int_distribution<uint32_t> node(0, n - 1);
  for (int c = 0; c < 300; ++c) {
    fusion::GraphTerms::Constraint k;
    for (size_t a = 0; a < 4; ++a) {
      do k.node[a] = node(rng);
      while (std::find(k.node.begin(), k.node.begin() + long(a), k.node[a]) != k.node.begin() + long(a));
      k.weight[a] = 0.1 + std::abs(u(rng));
    }
    double sum = 0;
    for (double w : k.weight) sum += w;
    for (double& w : k.weight) w /= sum;
    k.source = p.terms.positions[k.node[0]] + 0.05 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    k.target = p.motion * k.source;
    p.terms.constraints.push_back(k);
  }
  return p;
}

TEST(GraphSolver, RigidMotionIsFoundWhateverNodesTheTermsJoin) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const RigidProblem p = rigidProblem(seed);
    const fusion::GraphSolution s = fusion::solveGraph(p.terms, 20);
    ASSERT_TRUE(s.usable);
    EXPECT_GT(s.initial_cost, 1e-3);
    EXPECT_LT(s.final_cost, 1e-9 * s.initial_cost);
    for (size_t j = 0; j < p.terms.positions.size(); ++j) {
      const Eigen::Vector3d& g = p.terms.positions[j];
      EXPECT_LT((s.R[j] - p.motion.linear()).norm(), 1e-4) << "node " << j;
      EXPECT_LT((g + s.t[j] - p.motion * g).norm(), 1e-5) << "node " << j;
    }
  }
}

TEST(GraphSolver, FixedNodesKeepTheIdentityAndTheRestStillMeetsTheConstraints) {
  RigidProblem p = rigidProblem(4);
  // The first 10 nodes fixed; only constraints without them (they could not be met).
  for (size_t j = 0; j < 10; ++j) p.terms.fixed[j] = true;
  std::vector<fusion::GraphTerms::Constraint> kept;
  for (const auto& c : p.terms.constraints)
    if (std::all_of(c.node.begin(), c.node.end(), [](uint32_t j) { return j >= 10; })) kept.push_back(c);
  ASSERT_GT(kept.size(), 50u);
  p.terms.constraints = kept;
  const fusion::GraphSolution s = fusion::solveGraph(p.terms, 20);
  ASSERT_TRUE(s.usable);
  for (size_t j = 0; j < 10; ++j) {
    EXPECT_EQ(s.R[j], Eigen::Matrix3d::Identity()) << "node " << j;
    EXPECT_EQ(s.t[j], Eigen::Vector3d::Zero()) << "node " << j;
  }
  double worst = 0, before = 0;
  for (const auto& c : p.terms.constraints) {
    before = std::max(before, (c.target - c.source).norm());
    Eigen::Vector3d phi = Eigen::Vector3d::Zero();
    for (size_t a = 0; a < 4; ++a) {
      const Eigen::Vector3d& g = p.terms.positions[c.node[a]];
      phi += c.weight[a] * (s.R[c.node[a]] * (c.source - g) + g + s.t[c.node[a]]);
    }
    worst = std::max(worst, (phi - c.target).norm());
  }
  EXPECT_GT(before, 0.03);
  EXPECT_LT(worst, 0.2 * before) << "the free nodes meet the constraints (the fixed ones pull through E_reg only)";
  EXPECT_LT(s.final_cost, 1e-2 * s.initial_cost);
}

}  // namespace
}  // namespace vklabel
