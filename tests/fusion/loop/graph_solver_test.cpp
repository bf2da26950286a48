// The deformation energy's solver (core/fusion/loop/graph_solver.h) on problems whose minimum is
// known: constraints that one rigid motion meets exactly are met by every node moving rigidly
// (zero cost), whatever nodes the terms join (a wide profile), and fixed nodes do not move; and
// on a small bent problem, step for step the same as a dense reference (the same
// Levenberg-Marquardt on a finite-difference Jacobian and a dense Cholesky), which checks the
// solver's Jacobians, its assembly of J^T J and its banded factorisation.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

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

// The energy's residuals (graph_solver.h) at x, 12 per node: R_j row-major, then t_j.
Eigen::VectorXd residuals(const fusion::GraphTerms& t, const Eigen::VectorXd& x) {
  auto R = [&](size_t j) {
    Eigen::Matrix3d M;
    for (int i = 0; i < 9; ++i) M(i / 3, i % 3) = x[Eigen::Index(12 * j) + i];
    return M;
  };
  auto tr = [&](size_t j) { return Eigen::Vector3d(x.segment<3>(Eigen::Index(12 * j) + 9)); };
  std::vector<double> r;
  const double sr = std::sqrt(t.w_rot), sg = std::sqrt(t.w_reg), sc = std::sqrt(t.w_con);
  for (size_t j = 0; j < t.positions.size(); ++j) {
    const Eigen::Matrix3d M = R(j);
    for (int a = 0; a < 3; ++a)
      for (int b = a; b < 3; ++b) r.push_back(sr * (M.col(a).dot(M.col(b)) - (a == b ? 1.0 : 0.0)));
  }
  auto push = [&](const Eigen::Vector3d& v) { r.insert(r.end(), v.data(), v.data() + 3); };
  for (const auto& e : t.regularisation) {
    const Eigen::Vector3d &gj = t.positions[e.j], &gk = t.positions[e.k];
    push(sg * (R(e.j) * (gk - gj) + gj + tr(e.j) - gk - tr(e.k)));
  }
  for (const auto& c : t.constraints) {
    Eigen::Vector3d phi = Eigen::Vector3d::Zero();
    for (size_t a = 0; a < 4; ++a) {
      const Eigen::Vector3d& g = t.positions[c.node[a]];
      phi += c.weight[a] * (R(c.node[a]) * (c.source - g) + g + tr(c.node[a]));
    }
    push(sc * (phi - c.target));
  }
  return Eigen::Map<Eigen::VectorXd>(r.data(), Eigen::Index(r.size()));
}

// solveGraph's Levenberg-Marquardt (damping, gain ratio, stopping rules) on dense matrices, the
// Jacobian by central differences (exact but for rounding: the residuals are quadratic).
fusion::GraphSolution denseReference(const fusion::GraphTerms& t, int max_iterations) {
  const size_t n = t.positions.size();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(Eigen::Index(12 * n));
  for (size_t j = 0; j < n; ++j) x[Eigen::Index(12 * j)] = x[Eigen::Index(12 * j) + 4] = x[Eigen::Index(12 * j) + 8] = 1;
  std::vector<Eigen::Index> free;
  for (size_t j = 0; j < n; ++j)
    if (!t.fixed[j])
      for (int i = 0; i < 12; ++i) free.push_back(Eigen::Index(12 * j) + i);
  Eigen::MatrixXd J;
  Eigen::VectorXd r;
  auto linearise = [&] {
    r = residuals(t, x);
    J.resize(r.size(), Eigen::Index(free.size()));
    for (size_t c = 0; c < free.size(); ++c) {
      const double h = 1e-4;
      Eigen::VectorXd xp = x, xm = x;
      xp[free[c]] += h, xm[free[c]] -= h;
      J.col(Eigen::Index(c)) = (residuals(t, xp) - residuals(t, xm)) / (2 * h);
    }
    return 0.5 * r.squaredNorm();
  };
  fusion::GraphSolution out;
  double cost = linearise();
  out.initial_cost = cost;
  double lambda = 1e-4, nu = 2;
  for (int it = 0; it < max_iterations && cost > 0; ++it) {
    const Eigen::MatrixXd H = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    Eigen::MatrixXd A = H;
    A.diagonal() += lambda * H.diagonal().cwiseMax(1e-6).cwiseMin(1e32);
    const Eigen::LLT<Eigen::MatrixXd> llt(A);
    if (llt.info() != Eigen::Success) {
      lambda *= nu, nu *= 2;
      continue;
    }
    const Eigen::VectorXd d = llt.solve(-g);
    if (d.norm() <= 1e-8 * (x.norm() + 1e-8)) break;
    Eigen::VectorXd trial = x;
    for (size_t c = 0; c < free.size(); ++c) trial[free[c]] += d[Eigen::Index(c)];
    const double new_cost = 0.5 * residuals(t, trial).squaredNorm();
    const double model_decrease = -d.dot(g) - 0.5 * d.dot(H * d);
    const double rho = model_decrease > 0 ? (cost - new_cost) / model_decrease : -1;
    if (!(rho > 1e-3)) {
      lambda *= nu, nu *= 2;
      continue;
    }
    x = trial;
    ++out.iterations;
    const double decrease = cost - new_cost;
    cost = linearise();
    lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
    nu = 2;
    if (decrease <= 1e-6 * (cost + decrease)) break;
  }
  out.final_cost = cost;
  for (size_t j = 0; j < n; ++j) {
    Eigen::Matrix3d R;
    for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = x[Eigen::Index(12 * j) + i];
    out.R.push_back(R);
    out.t.push_back(x.segment<3>(Eigen::Index(12 * j) + 9));
  }
  out.usable = true;
  return out;
}

TEST(GraphSolver, EqualsADenseReferenceStepForStep) {
  // 16 nodes on a curve, the first 3 fixed; constraints on 4 nodes within 6 of each other in
  // creation order (a band, as the graph's temporal candidates make it) bent away from their
  // sources, so that the nodes rotate and E_rot and E_reg pull against E_con.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  fusion::GraphTerms terms;
  const int n = 16;
  for (int j = 0; j < n; ++j) {
    terms.positions.push_back(Eigen::Vector3d(0.1 * j, 0.2 * std::sin(0.4 * j), 1.0 + 0.05 * u(rng)));
    terms.fixed.push_back(j < 3);
    for (int d : {-2, -1, 1, 2})
      if (j + d >= 0 && j + d < n) terms.regularisation.push_back({uint32_t(j), uint32_t(j + d)});
  }
  std::uniform_int_distribution<uint32_t> start(0, n - 6), offset(0, 5);
  for (int c = 0; c < 60; ++c) {
    fusion::GraphTerms::Constraint k;
    const uint32_t lo = start(rng);
    for (size_t a = 0; a < 4; ++a) {
      do k.node[a] = lo + offset(rng);
      while (std::find(k.node.begin(), k.node.begin() + long(a), k.node[a]) != k.node.begin() + long(a));
      k.weight[a] = 0.1 + std::abs(u(rng));
    }
    if (std::all_of(k.node.begin(), k.node.end(), [&](uint32_t j) { return terms.fixed[j]; })) continue;
    double sum = 0;
    for (double w : k.weight) sum += w;
    for (double& w : k.weight) w /= sum;
    k.source = terms.positions[k.node[0]] + 0.05 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const double bend = 0.15 * std::max(0.0, k.source.x() - 0.5);  // radians, about z through x = 0.5 m
    k.target = Eigen::AngleAxisd(bend, Eigen::Vector3d::UnitZ()) * (k.source - Eigen::Vector3d(0.5, 0, 0)) +
               Eigen::Vector3d(0.5, 0, 0.01 * u(rng));
    terms.constraints.push_back(k);
  }
  const fusion::GraphSolution got = fusion::solveGraph(terms, 20), want = denseReference(terms, 20);
  ASSERT_TRUE(got.usable);
  EXPECT_GE(want.iterations, 3) << "a problem that takes several steps";
  EXPECT_EQ(got.iterations, want.iterations);
  EXPECT_NEAR(got.initial_cost, want.initial_cost, 1e-12 * want.initial_cost);
  EXPECT_NEAR(got.final_cost, want.final_cost, 1e-6 * want.final_cost);
  EXPECT_LT(want.final_cost, 0.1 * want.initial_cost);
  double max_rotation = 0;
  for (size_t j = 0; j < terms.positions.size(); ++j) {
    EXPECT_LT((got.R[j] - want.R[j]).norm(), 1e-8) << "node " << j;
    EXPECT_LT((got.t[j] - want.t[j]).norm(), 1e-8) << "node " << j;
    max_rotation = std::max(max_rotation, (want.R[j] - Eigen::Matrix3d::Identity()).norm());
  }
  EXPECT_GT(max_rotation, 0.05) << "the nodes rotate: E_rot is exercised";
}

}  // namespace
}  // namespace vklabel
