#pragma once
// Loop closure for the surfel map (ElasticFusion, Whelan et al. IJRR'16 Sec. 5-6): the active
// model's view is registered against the inactive model's view (local loop: predicted at the
// current pose; global loop: at a fern keyframe's pose); an accepted registration becomes
// constraints on a deformation graph (deformation_graph.h), optimised on the CPU and applied
// to the surfels on the GPU, to the camera trajectory and to the keyframe poses. The inactive
// surfels that were matched are reactivated, so fusion continues on the old surface.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/fusion/loop/deformation_graph.h"
#include "core/fusion/loop/ferns.h"
#include "core/fusion/loop/graph_sampler.h"
#include "core/fusion/maps.h"
#include "core/fusion/predict.h"
#include "core/fusion/track.h"
#include "core/fusion/layout.h"

namespace vklabel::fusion {

enum class LoopKind { None, Local, Global, Relocalisation };
const char* loopKindName(LoopKind k);

// Wall time (ms) of one loop-closure attempt by step; steps not reached stay 0.
struct LoopCost {
  double inactive = 0;      // inactive-model prediction, index-map readbacks
  double registration = 0;  // active view as a tracker frame, model-to-model ICP
  double sampling = 0;      // graph nodes and constraint surfels on the GPU, read back (GraphSampler)
  double solve = 0;         // the graph's optimisation (graph_solver.h, CPU)
  double weights = 0;       // each surfel's nodes and weights, surfel_node_weights.comp
  double apply = 0;         // nodes uploaded, surfel_deform.comp
  double poses = 0;         // trajectory and keyframe poses
  double reactivate = 0;    // surfel_reactivate.comp
  LoopCost& operator+=(const LoopCost& o);
  // (name, ms) of each step above, in order, for printing.
  std::vector<std::pair<const char*, double>> steps() const;
};

struct LoopEvent {
  LoopKind kind = LoopKind::None;
  bool deformed = false;          // false: the models already agreed, surfels only reactivated
  std::string rejected;           // why an attempt was refused (kind None); no commas (CSV)
  double correction_m = 0.0, correction_deg = 0.0;  // of the current pose
  // World frame, the active model onto the inactive one: pose after = correction * pose before.
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();
  // inlier_fraction: of the smaller of the two views' pixels; covariance: relativePoseCovariance.
  double rmse_m = 0.0, inlier_fraction = 0.0, covariance = 0.0;
  double inactive_fraction = 0.0;  // of the image covered by the inactive model's view (or its bound, see close)
  uint32_t constraints = 0;
  int graph_nodes = 0, iterations = 0;
  double max_constraint_error_m = 0.0;
  double ms = 0.0;                // wall time of the whole event (registration, solve, apply)
  LoopCost cost;                  // ms by step
};

// The registration's pose covariance (J^T W J)^-1 relative to its mean information per
// direction (the trace of the translation block / 3; ICP normals are unit vectors, so that is
// the rows' summed weight / 3): the largest diagonal entry, translation in m^2 per m^2,
// rotation in rad^2 per m^2. For translation 1 when the normals spread evenly over all
// directions and 1 / f for a direction that gets a fraction f of the mean; a rotation counts
// against the points' spread (about 10 for a metre's spread off the view axis at 2 m); infinite
// for a degenerate scene (a plane, a corridor). Unlike the covariance itself it does not shrink with the pixel count or grow with
// the noise model's weights at range, neither of which says whether the overlap pins the pose.
double relativePoseCovariance(const Eigen::Matrix<double, 6, 6>& JtJ);

// A loop's constraints on the deformation graph, one pair per constraint-grid cell: the active
// surfel goes where the registration puts it (correction, world frame), the inactive one stays
// (a pin). Only active surfels created within active_window frames before `time` are moved: an
// older one is active because the camera saw it again, and the graph attaches it to the nodes
// of its creation time, which it shares with the inactive surfels made with it; moving it and
// pinning those would ask the same nodes to stay and to move, a deformation that misses its
// constraints (on 7-Scenes it refused almost every registration on the way back).
std::vector<DeformationConstraint> loopConstraints(const std::vector<GridCell>& cells,
                                                   const Eigen::Isometry3d& correction, uint32_t time,
                                                   uint32_t active_window);

// Applies a deformation graph to the GPU surfels.
class SurfelDeformer {
 public:
  explicit SurfelDeformer(const gpu::Context& ctx);
  // Every surfel of `surfels.map()` moves by the graph: its nodes and weights are chosen on the
  // GPU (shaders/surfel_node_weights.comp; CPU reference DeformationGraph::weightsFor), then
  // applied (surfel_deform.comp; reference deformPoint, deformNormal). Returns the wall time of
  // each of the two passes.
  struct Times {
    double weights_ms = 0, apply_ms = 0;
  };
  Times apply(const SurfelStore& surfels, const DeformationGraph& graph) const;
  // The nodes and weights surfel_node_weights.comp gives each surfel, in buffer order.
  std::vector<NodeWeights> weights(const SurfelStore& surfels, const DeformationGraph& graph) const;
  // Surfels within depth_window_m of the surface of `view` (predicted at view.T_world_camera
  // with intrinsics K) become active at frame `time`.
  void reactivate(const SurfelStore& surfels, const ModelPrediction& view, const Intrinsics& K, uint32_t time,
                  float depth_window_m) const;

 private:
  void computeWeights(const SurfelStore& surfels, const DeformationGraph& graph,
                      gpu::Buffer<fusion::layout::SurfelNodes>& out) const;
  const gpu::Context& ctx_;
  gpu::ComputePipeline weights_, deform_, reactivate_;
  mutable gpu::Buffer<fusion::layout::SurfelNodes> weight_buffer_;
};

class LoopCloser {
 public:
  LoopCloser(const gpu::Context& ctx, const FusionConfig& config, const Intrinsics& K);

  struct Result {
    bool accepted = false;
    Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  // corrected current pose
    LoopEvent event;
  };
  // `active` was predicted (active surfels) at the current pose; the inactive model is
  // predicted at `T_guess` and the active view registered against it starting from T_guess.
  // On acceptance the map, `trajectory` (pose per frame time) and `keyframes` are deformed.
  // inactive_bound, when known, bounds the inactive view's coverage from above
  // (ModelPredictor::inactiveCoverageBound at T_guess): below loop_min_inactive_fraction the
  // attempt ends there, without predicting the inactive model.
  Result close(LoopKind kind, SurfelStore& surfels, const ModelPrediction& active, const Eigen::Isometry3d& T_guess,
               uint32_t time, const ModelPredictor& predictor, const Tracker& tracker,
               std::vector<Eigen::Isometry3d>& trajectory, std::vector<FernKeyframe>& keyframes,
               std::optional<double> inactive_bound = std::nullopt);

  // A prediction of the whole map at a pose (relocalisation), kept here as scratch space.
  ModelPrediction& scratch() { return inactive_; }
  const SurfelDeformer& deformer() const { return deformer_; }

 private:
  const gpu::Context& ctx_;
  FusionConfig config_;
  Intrinsics K_;
  SurfelDeformer deformer_;
  GraphSampler sampler_;
  gpu::ComputePipeline to_frame_;
  kernels::KeyCounter key_counter_;
  gpu::Buffer<uint32_t> key_counts_;  // {active, inactive} pixels with a surfel, host-visible
  PreprocessedFrame active_frame_;  // the active view as a tracker input
  std::optional<uint32_t> last_deformation_;  // frame of the last deforming loop
  ModelPrediction inactive_;
};

}  // namespace vklabel::fusion
