#include "core/fusion/loop/deformation_graph.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <numeric>

#include "core/fusion/loop/graph_solver.h"
#include "core/types/error.h"

static_assert(vklabel::fusion::kNodesPerPoint == 4, "graph_solver.h takes 4 nodes per constraint");

namespace vklabel::fusion {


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
  GraphTerms terms;
  terms.w_rot = config_.w_rot, terms.w_reg = config_.w_reg, terms.w_con = config_.w_con;
  for (size_t j = 0; j < nodes_.size(); ++j) {
    terms.positions.push_back(nodes_[j].position);
    terms.fixed.push_back(fixed_through && nodes_[j].time <= *fixed_through);
    // Neighbours in time order: the node_neighbours nearest indices (shifted at the ends).
    const size_t k = std::min(size_t(config_.node_neighbours), nodes_.size() - 1);
    size_t first = j > k / 2 ? j - k / 2 : 0;
    first = std::min(first, nodes_.size() - 1 - k);
    for (size_t m = first; m <= first + k; ++m)
      if (m != j) terms.regularisation.push_back({uint32_t(j), uint32_t(m)});
  }
  std::vector<const DeformationConstraint*> used;
  for (const auto& c : constraints) {
    const NodeWeights w = weightsFor(c.source, c.time);
    if (std::all_of(w.node.begin(), w.node.end(), [&](uint32_t j) { return terms.fixed[j]; })) continue;
    used.push_back(&c);
    GraphTerms::Constraint tc{w.node, {}, c.source, c.target};
    for (int j = 0; j < kNodesPerPoint; ++j) tc.weight[size_t(j)] = w.weight[size_t(j)];
    terms.constraints.push_back(tc);
  }
  const GraphSolution solution = solveGraph(terms, config_.max_iterations);
  out.iterations = solution.iterations;
  out.initial_cost = solution.initial_cost;
  out.final_cost = solution.final_cost;
  for (size_t j = 0; j < nodes_.size(); ++j) nodes_[j].R = solution.R[j], nodes_[j].t = solution.t[j];
  out.usable = solution.usable;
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
