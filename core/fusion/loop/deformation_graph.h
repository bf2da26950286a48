#pragma once
// Embedded deformation graph (Sumner et al. SIGGRAPH'07) as ElasticFusion closes loops with it
// (Whelan et al. IJRR'16 Sec. 5): nodes sampled from the surfel map, each an affine transform
// (R_j, t_j) about its position g_j. A point p with node weights w_j moves to
//   phi(p) = sum_j w_j (R_j (p - g_j) + g_j + t_j),
// its normal to normalize(sum_j w_j R_j^-T n). Nodes are ordered by creation time and connected
// to their neighbours in that order; a point is attached to the nearest nodes among those
// created closest to it in time, so the surface seen at the start of a loop and the one seen
// at its end deform independently even where they overlap in space (ElasticFusion Sec. 5.1).
// The optimisation (graph_solver.h, Levenberg-Marquardt) minimises
//   w_rot E_rot (R_j orthonormal) + w_reg E_reg (neighbours agree) + w_con E_con (constraints).
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/types/intrinsics.h"

namespace vklabel::fusion {

struct DeformationConfig {
  int max_nodes = 256;          // EF samples its graph from the map at a fixed rate
  int node_neighbours = 4;      // EF: 4 (graph connectivity, in time order)
  int temporal_candidates = 16; // nodes nearest in creation time searched for a point's 4 nodes
  double w_rot = 1.0;           // EF: 1
  double w_reg = 10.0;          // EF: 10
  double w_con = 100.0;         // EF: 100
  int max_iterations = 20;      // Levenberg-Marquardt iterations (EF: Gauss-Newton, few)
};

// The nodes influencing one point and their weights (sum 1); kNodesPerPoint distinct nodes.
constexpr int kNodesPerPoint = 4;
struct NodeWeights {
  std::array<uint32_t, kNodesPerPoint> node{};
  std::array<float, kNodesPerPoint> weight{};
};

// phi(source) should equal target (world frame, metres). A pin is a constraint with
// target == source: that part of the map stays where it is.
struct DeformationConstraint {
  Eigen::Vector3d source;
  uint32_t time = 0;  // creation frame of the surfel at `source` (selects its nodes)
  Eigen::Vector3d target;
};

struct DeformationNode {
  Eigen::Vector3d position;  // g_j, world frame
  uint32_t time = 0;         // creation frame of the surfel it was sampled from
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

// What a camera saw when it was tracked, for moving its pose with the map: the nodes in front of
// it, up to max_depth_m, that project into its image and were created at most `window` frames
// before its frame (the active model it was tracked against: later nodes did not exist yet,
// older ones were inactive, e.g. the first copy of a surface when the loop end sees it).
struct CameraView {
  Intrinsics K;
  double max_depth_m = 3.0;
  uint32_t window = 200;
};

struct DeformationSolve {
  bool usable = false;        // the solver finished and produced finite transforms
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  size_t constraints = 0;               // used: those with a node that is not fixed
  double max_constraint_error_m = 0.0;  // |phi(source) - target| after the solve, over those used
};

// The ranks, in the map ordered by (creation time, x, y, z), of the min(max_nodes, count) nodes
// sampled evenly from `count` surfels: node k is rank floor((2k + 1) count / (2 n)) (the middle of
// its n-th of the map). GraphSampler::nodes samples them on the GPU.
std::vector<uint32_t> nodeSampleRanks(uint32_t count, int max_nodes);

class DeformationGraph {
 public:
  // `nodes` (sorted by creation time, more than kNodesPerPoint) as GraphSampler::nodes samples
  // them from the map, identity transforms.
  explicit DeformationGraph(std::vector<DeformationNode> nodes, const DeformationConfig& config = {});

  NodeWeights weightsFor(const Eigen::Vector3d& p, uint32_t time) const;
  // Optimises the node transforms (starting from identity) for the constraints. Nodes created
  // at or before `fixed_through` keep the identity, and constraints on fixed nodes only are
  // dropped (ElasticFusion's lastDeformTime: a loop moves only what was created since the
  // last deforming one, which already made the older map consistent).
  DeformationSolve optimise(const std::vector<DeformationConstraint>& constraints,
                            std::optional<uint32_t> fixed_through = std::nullopt);

  Eigen::Vector3d deformPoint(const Eigen::Vector3d& p, const NodeWeights& w) const;
  Eigen::Vector3d deformNormal(const Eigen::Vector3d& n, const NodeWeights& w) const;
  // A camera pose of frame `time` moves with the surfaces it saw: by the rigid transform that
  // best maps the nodes it saw (`view`) onto their deformed positions g_j + t_j (least
  // squares, Umeyama 1991), so the camera sees them where it saw them before. With fewer than
  // kNodesPerPoint nodes in view, the nodes created nearest its time are used.
  Eigen::Isometry3d deformPose(const Eigen::Isometry3d& T_world_camera, uint32_t time, const CameraView& view) const;

  const std::vector<DeformationNode>& nodes() const { return nodes_; }
  const DeformationConfig& config() const { return config_; }

 private:
  // Indices into nodes_ of the candidates nearest in time to `time`.
  std::pair<size_t, size_t> temporalRange(uint32_t time) const;
  DeformationConfig config_;
  std::vector<DeformationNode> nodes_;  // sorted by time
};

}  // namespace vklabel::fusion
