#include "core/fusion/deformation_graph.h"

#include <ceres/ceres.h>

#include <Eigen/SVD>

#include <algorithm>
#include <numeric>
#include <tuple>

#include "core/types/error.h"

namespace vklabel::fusion {

namespace {

// Node parameters: R row-major (9), then t (3).
constexpr int kNodeParams = 12;

template <typename T>
void applyNode(const T* x, const Eigen::Vector3d& g, const Eigen::Vector3d& p, T out[3]) {
  const T d[3] = {T(p.x() - g.x()), T(p.y() - g.y()), T(p.z() - g.z())};
  for (int r = 0; r < 3; ++r) out[r] = x[3 * r] * d[0] + x[3 * r + 1] * d[1] + x[3 * r + 2] * d[2] + T(g[r]) + x[9 + r];
}

// E_rot: the columns of R_j orthonormal (Sumner et al. Rot(R)).
struct RotationCost {
  double sqrt_w;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    auto col = [&](int c, int i) { return x[3 * i + c]; };
    auto dot = [&](int a, int b) { return col(a, 0) * col(b, 0) + col(a, 1) * col(b, 1) + col(a, 2) * col(b, 2); };
    r[0] = T(sqrt_w) * dot(0, 1);
    r[1] = T(sqrt_w) * dot(0, 2);
    r[2] = T(sqrt_w) * dot(1, 2);
    r[3] = T(sqrt_w) * (dot(0, 0) - T(1));
    r[4] = T(sqrt_w) * (dot(1, 1) - T(1));
    r[5] = T(sqrt_w) * (dot(2, 2) - T(1));
    return true;
  }
};

// E_reg: node j's transform predicts where its neighbour k goes.
struct RegularisationCost {
  Eigen::Vector3d gj, gk;
  double sqrt_w;
  template <typename T>
  bool operator()(const T* xj, const T* xk, T* r) const {
    T pj[3];
    applyNode(xj, gj, gk, pj);
    for (int i = 0; i < 3; ++i) r[i] = T(sqrt_w) * (pj[i] - (T(gk[i]) + xk[9 + i]));
    return true;
  }
};

// E_con: phi(source) = target through the point's kNodesPerPoint nodes.
struct ConstraintCost {
  Eigen::Vector3d source, target;
  std::array<Eigen::Vector3d, kNodesPerPoint> g;
  std::array<double, kNodesPerPoint> w;
  double sqrt_w;
  template <typename T>
  bool operator()(const T* x0, const T* x1, const T* x2, const T* x3, T* r) const {
    const T* xs[kNodesPerPoint] = {x0, x1, x2, x3};
    T sum[3] = {T(0), T(0), T(0)};
    for (int j = 0; j < kNodesPerPoint; ++j) {
      T pj[3];
      applyNode(xs[j], g[size_t(j)], source, pj);
      for (int i = 0; i < 3; ++i) sum[i] += T(w[size_t(j)]) * pj[i];
    }
    for (int i = 0; i < 3; ++i) r[i] = T(sqrt_w) * (sum[i] - T(target[i]));
    return true;
  }
};

}  // namespace

DeformationGraph::DeformationGraph(const std::vector<Eigen::Vector3f>& positions, const std::vector<uint32_t>& times,
                                   const DeformationConfig& config)
    : config_(config) {
  VKL_CHECK(positions.size() == times.size()) << "deformation graph: " << positions.size() << " positions but "
                                              << times.size() << " creation times";
  VKL_CHECK(positions.size() > size_t(kNodesPerPoint)) << "deformation graph: needs more than " << kNodesPerPoint
                                                       << " points, got " << positions.size();
  VKL_CHECK(config.max_nodes > kNodesPerPoint && config.node_neighbours >= 1 &&
            config.temporal_candidates > kNodesPerPoint)
      << "deformation graph: max_nodes and temporal_candidates must exceed " << kNodesPerPoint;
  // Order by creation time, ties (surfels of one frame) by position, so the nodes do not
  // depend on buffer order. The map is kept in creation order and appended in pixel order, so
  // only the ties usually need sorting.
  std::vector<uint32_t> order(positions.size());
  std::iota(order.begin(), order.end(), 0u);
  auto by_time = [&](uint32_t a, uint32_t b) {
    if (times[a] != times[b]) return times[a] < times[b];
    const Eigen::Vector3f &pa = positions[a], &pb = positions[b];
    return std::tie(pa.x(), pa.y(), pa.z()) < std::tie(pb.x(), pb.y(), pb.z());
  };
  if (!std::is_sorted(order.begin(), order.end(), by_time)) std::stable_sort(order.begin(), order.end(), by_time);
  const size_t n = std::min(size_t(config.max_nodes), positions.size());
  nodes_.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const uint32_t i = order[size_t((double(k) + 0.5) * double(positions.size()) / double(n))];
    nodes_[k].position = positions[i].cast<double>();
    nodes_[k].time = times[i];
  }
}

std::pair<size_t, size_t> DeformationGraph::temporalRange(uint32_t time) const {
  const size_t want = std::min(nodes_.size(), size_t(config_.temporal_candidates));
  const auto it = std::lower_bound(nodes_.begin(), nodes_.end(), time,
                                   [](const DeformationNode& a, uint32_t t) { return a.time < t; });
  const size_t centre = size_t(it - nodes_.begin());
  const size_t lo = std::min(centre > want / 2 ? centre - want / 2 : 0, nodes_.size() - want);
  return {lo, lo + want};
}

NodeWeights DeformationGraph::weightsFor(const Eigen::Vector3d& p, uint32_t time) const {
  const auto [lo, hi] = temporalRange(time);
  std::vector<std::pair<double, uint32_t>> cand;
  cand.reserve(hi - lo);
  for (size_t j = lo; j < hi; ++j) cand.push_back({(nodes_[j].position - p).norm(), uint32_t(j)});
  std::partial_sort(cand.begin(), cand.begin() + kNodesPerPoint + 1, cand.end());
  // Sumner et al.: w_j = (1 - |p - g_j| / d_max)^2, d_max the distance to the next node.
  const double d_max = cand[kNodesPerPoint].first;
  NodeWeights w;
  double sum = 0;
  for (int j = 0; j < kNodesPerPoint; ++j) {
    const double x = d_max > 0 ? 1.0 - cand[size_t(j)].first / d_max : 0.0;
    w.node[size_t(j)] = cand[size_t(j)].second;
    w.weight[size_t(j)] = float(x * x);
    sum += x * x;
  }
  for (auto& v : w.weight) v = sum > 1e-12 ? float(v / sum) : 1.0f / kNodesPerPoint;  // ties: equal
  return w;
}

DeformationSolve DeformationGraph::optimise(const std::vector<DeformationConstraint>& constraints) {
  DeformationSolve out;
  std::vector<std::array<double, kNodeParams>> x(nodes_.size());
  for (auto& v : x) v = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  ceres::Problem problem;
  for (size_t j = 0; j < nodes_.size(); ++j) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RotationCost, 6, kNodeParams>(
                                 new RotationCost{std::sqrt(config_.w_rot)}),
                             nullptr, x[j].data());
    // Neighbours in time order: the node_neighbours nearest indices (shifted at the ends).
    const size_t k = std::min(size_t(config_.node_neighbours), nodes_.size() - 1);
    size_t first = j > k / 2 ? j - k / 2 : 0;
    first = std::min(first, nodes_.size() - 1 - k);
    for (size_t m = first; m <= first + k; ++m) {
      if (m == j) continue;
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RegularisationCost, 3, kNodeParams, kNodeParams>(
                                   new RegularisationCost{nodes_[j].position, nodes_[m].position, std::sqrt(config_.w_reg)}),
                               nullptr, x[j].data(), x[m].data());
    }
  }
  for (const auto& c : constraints) {
    const NodeWeights w = weightsFor(c.source, c.time);
    auto* cost = new ConstraintCost{c.source, c.target, {}, {}, std::sqrt(config_.w_con)};
    for (int j = 0; j < kNodesPerPoint; ++j) {
      cost->g[size_t(j)] = nodes_[w.node[size_t(j)]].position;
      cost->w[size_t(j)] = w.weight[size_t(j)];
    }
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<ConstraintCost, 3, kNodeParams, kNodeParams, kNodeParams, kNodeParams>(cost),
        nullptr, x[w.node[0]].data(), x[w.node[1]].data(), x[w.node[2]].data(), x[w.node[3]].data());
  }
  ceres::Solver::Options options;
  options.max_num_iterations = config_.max_iterations;
  options.linear_solver_type = ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ||
                                       ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE)
                                   ? ceres::SPARSE_NORMAL_CHOLESKY
                                   : ceres::DENSE_QR;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  out.iterations = int(summary.iterations.size());
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  bool finite = summary.termination_type != ceres::FAILURE;
  for (size_t j = 0; j < nodes_.size(); ++j) {
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(x[j].data());
    const Eigen::Vector3d t(x[j][9], x[j][10], x[j][11]);
    finite = finite && R.allFinite() && t.allFinite();
    nodes_[j].R = R;
    nodes_[j].t = t;
  }
  out.usable = finite;
  for (const auto& c : constraints)
    out.max_constraint_error_m =
        std::max(out.max_constraint_error_m, (deformPoint(c.source, weightsFor(c.source, c.time)) - c.target).norm());
  return out;
}

Eigen::Vector3d DeformationGraph::deformPoint(const Eigen::Vector3d& p, const NodeWeights& w) const {
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int j = 0; j < kNodesPerPoint; ++j) {
    const DeformationNode& nd = nodes_[w.node[size_t(j)]];
    out += double(w.weight[size_t(j)]) * (nd.R * (p - nd.position) + nd.position + nd.t);
  }
  return out;
}

Eigen::Vector3d DeformationGraph::deformNormal(const Eigen::Vector3d& n, const NodeWeights& w) const {
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int j = 0; j < kNodesPerPoint; ++j)
    out += double(w.weight[size_t(j)]) * (nodes_[w.node[size_t(j)]].R.inverse().transpose() * n);
  return out.normalized();
}

namespace {

// Nearest rotation to M (polar decomposition through the SVD).
Eigen::Matrix3d nearestRotation(const Eigen::Matrix3d& M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  if ((U * svd.matrixV().transpose()).determinant() < 0) U.col(2) *= -1;
  return U * svd.matrixV().transpose();
}

}  // namespace

Eigen::Isometry3d DeformationGraph::deformPose(const Eigen::Isometry3d& T, uint32_t time) const {
  // The camera is metres away from its nodes: their transforms are made rigid first, so the
  // small non-rigidity E_rot allows is not amplified by that lever arm.
  const auto [lo, hi] = temporalRange(time);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
  for (size_t j = lo; j < hi; ++j) {
    const DeformationNode& nd = nodes_[j];
    const Eigen::Matrix3d Q = nearestRotation(nd.R);
    c += Q * (T.translation() - nd.position) + nd.position + nd.t;
    R += Q;
  }
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = nearestRotation(R) * T.linear();
  out.translation() = c / double(hi - lo);
  return out;
}

}  // namespace vklabel::fusion
