#include "core/fusion/loop/deformation_graph.h"

#include <ceres/ceres.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <numeric>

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

std::vector<uint32_t> nodeSampleRanks(uint32_t count, int max_nodes) {
  const uint64_t n = std::min<uint64_t>(uint64_t(std::max(max_nodes, 0)), count);
  std::vector<uint32_t> ranks(n);
  for (uint64_t k = 0; k < n; ++k) ranks[k] = uint32_t((2 * k + 1) * uint64_t(count) / (2 * n));
  return ranks;
}

DeformationGraph::DeformationGraph(std::vector<DeformationNode> nodes, const DeformationConfig& config)
    : config_(config), nodes_(std::move(nodes)) {
  VKL_CHECK(nodes_.size() > size_t(kNodesPerPoint)) << "deformation graph: needs more than " << kNodesPerPoint
                                                    << " nodes, got " << nodes_.size();
  VKL_CHECK(config.max_nodes > kNodesPerPoint && config.node_neighbours >= 1 &&
            config.temporal_candidates > kNodesPerPoint)
      << "deformation graph: max_nodes and temporal_candidates must exceed " << kNodesPerPoint;
  VKL_CHECK(std::is_sorted(nodes_.begin(), nodes_.end(),
                           [](const DeformationNode& a, const DeformationNode& b) { return a.time < b.time; }))
      << "deformation graph: nodes must be sorted by creation time (the map is kept in creation order)";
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

DeformationSolve DeformationGraph::optimise(const std::vector<DeformationConstraint>& constraints,
                                            std::optional<uint32_t> fixed_through) {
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
  auto fixed = [&](uint32_t j) { return fixed_through && nodes_[j].time <= *fixed_through; };
  std::vector<const DeformationConstraint*> used;
  for (const auto& c : constraints) {
    const NodeWeights w = weightsFor(c.source, c.time);
    if (std::all_of(w.node.begin(), w.node.end(), fixed)) continue;
    used.push_back(&c);
    auto* cost = new ConstraintCost{c.source, c.target, {}, {}, std::sqrt(config_.w_con)};
    for (int j = 0; j < kNodesPerPoint; ++j) {
      cost->g[size_t(j)] = nodes_[w.node[size_t(j)]].position;
      cost->w[size_t(j)] = w.weight[size_t(j)];
    }
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<ConstraintCost, 3, kNodeParams, kNodeParams, kNodeParams, kNodeParams>(cost),
        nullptr, x[w.node[0]].data(), x[w.node[1]].data(), x[w.node[2]].data(), x[w.node[3]].data());
  }
  for (size_t j = 0; j < nodes_.size(); ++j)
    if (fixed(uint32_t(j))) problem.SetParameterBlockConstant(x[j].data());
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
  out.constraints = used.size();
  for (const DeformationConstraint* c : used)
    out.max_constraint_error_m =
        std::max(out.max_constraint_error_m, (deformPoint(c->source, weightsFor(c->source, c->time)) - c->target).norm());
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

Eigen::Isometry3d DeformationGraph::deformPose(const Eigen::Isometry3d& T, uint32_t time,
                                              const CameraView& view) const {
  // A rigid fit over the nodes rather than the nodes' own transforms applied at the camera
  // centre (ElasticFusion's applyGraphToPoses): the camera is metres from its nodes, and the
  // small rotation of each node about its own position, poorly determined by E_reg, would move
  // it by centimetres over that lever arm; the nodes' translations, spread over the view,
  // determine its rotation well.
  const Eigen::Isometry3d T_camera_world = T.inverse();
  std::vector<size_t> seen;
  for (size_t j = 0; j < nodes_.size(); ++j) {
    const DeformationNode& nd = nodes_[j];
    if (nd.time > time || time - nd.time > view.window) continue;
    const Eigen::Vector3d p = T_camera_world * nd.position;
    if (p.z() <= 0 || p.z() > view.max_depth_m) continue;
    const double u = view.K.fx * p.x() / p.z() + view.K.cx, v = view.K.fy * p.y() / p.z() + view.K.cy;
    if (u >= -0.5 && v >= -0.5 && u < view.K.width - 0.5 && v < view.K.height - 0.5) seen.push_back(j);
  }
  if (seen.size() < size_t(kNodesPerPoint)) {
    const auto [lo, hi] = temporalRange(time);
    seen.resize(hi - lo);
    std::iota(seen.begin(), seen.end(), lo);
  }
  Eigen::Matrix3Xd before(3, seen.size()), after(3, seen.size());
  for (size_t k = 0; k < seen.size(); ++k) {
    const DeformationNode& nd = nodes_[seen[k]];
    before.col(Eigen::Index(k)) = nd.position;
    after.col(Eigen::Index(k)) = nd.position + nd.t;
  }
  const Eigen::Isometry3d motion(Eigen::umeyama(before, after, false));
  return motion * T;
}

}  // namespace vklabel::fusion
