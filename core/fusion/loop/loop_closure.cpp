#include "core/fusion/loop/loop_closure.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/fusion/layout.h"
#include "core/fusion/detail/pipeline_desc.h"
#include "core/fusion/shaders.h"

namespace vklabel::fusion {

namespace L = fusion::layout;
using gpu::divUp;

const char* loopKindName(LoopKind k) {
  switch (k) {
    case LoopKind::None: return "";
    case LoopKind::Local: return "local";
    case LoopKind::Global: return "global";
    case LoopKind::Relocalisation: return "relocalised";
  }
  return "?";
}

double relativePoseCovariance(const Eigen::Matrix<double, 6, 6>& JtJ) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(JtJ);
  if (!(eig.eigenvalues().minCoeff() > 0)) return 1e30;
  const double mean_information = JtJ.topLeftCorner<3, 3>().trace() / 3.0;
  return mean_information * JtJ.inverse().diagonal().maxCoeff();
}

LoopCost& LoopCost::operator+=(const LoopCost& o) {
  inactive += o.inactive, registration += o.registration, sampling += o.sampling, solve += o.solve;
  weights += o.weights, apply += o.apply, poses += o.poses, reactivate += o.reactivate;
  return *this;
}

std::vector<std::pair<const char*, double>> LoopCost::steps() const {
  return {{"inactive prediction + readback", inactive}, {"registration (model-to-model ICP)", registration},
          {"graph sampling (GPU nodes, constraints)", sampling}, {"graph solve (CPU)", solve},
          {"node weights per surfel (GPU)", weights}, {"deformation applied (GPU)", apply},
          {"trajectory + keyframe poses", poses}, {"reactivation", reactivate}};
}

SurfelDeformer::SurfelDeformer(const gpu::Context& ctx)
    : ctx_(ctx),
      weights_(ctx, desc(shaders::surfel_node_weights_comp, 3, sizeof(L::NodeWeightParams))),
      deform_(ctx, desc(shaders::surfel_deform_comp, 3, sizeof(L::DeformParams))),
      reactivate_(ctx, desc(shaders::surfel_reactivate_comp, 2, sizeof(L::ReactivateParams))) {}

void SurfelDeformer::computeWeights(const SurfelStore& surfels, const DeformationGraph& graph,
                                    gpu::Buffer<L::SurfelNodes>& out) const {
  std::vector<L::NodePoint> points(graph.nodes().size());
  for (size_t j = 0; j < points.size(); ++j) {
    const DeformationNode& n = graph.nodes()[j];
    points[j] = {float(n.position.x()), float(n.position.y()), float(n.position.z()), n.time};
  }
  gpu::Buffer<L::NodePoint> node_buffer(ctx_, points.size(), 0, gpu::Memory::HostVisible);
  node_buffer.upload(points);
  const L::NodeWeightParams p{surfels.count, uint32_t(points.size()),
                              uint32_t(std::min(points.size(), size_t(graph.config().temporal_candidates))), 0};
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    weights_.dispatch(cmd, {surfels.map(), node_buffer, out}, p, divUp(p.surfels, 256));
    gpu::computeBarrier(cmd);
  }, "loop_node_weights");
}

std::vector<NodeWeights> SurfelDeformer::weights(const SurfelStore& surfels, const DeformationGraph& graph) const {
  if (surfels.count == 0) return {};
  gpu::Buffer<L::SurfelNodes> buffer(ctx_, surfels.count);
  computeWeights(surfels, graph, buffer);
  const std::vector<L::SurfelNodes> packed = buffer.download();
  std::vector<NodeWeights> out(packed.size());
  for (size_t i = 0; i < packed.size(); ++i)
    for (int j = 0; j < kNodesPerPoint; ++j) {
      out[i].node[size_t(j)] = packed[i].node[j];
      out[i].weight[size_t(j)] = packed[i].weight[j];
    }
  return out;
}

SurfelDeformer::Times SurfelDeformer::apply(const SurfelStore& surfels, const DeformationGraph& graph) const {
  using clock = std::chrono::steady_clock;
  Times times;
  if (surfels.count == 0) return times;
  const auto t0 = clock::now();
  std::vector<L::DeformNode> nodes(graph.nodes().size());
  for (size_t j = 0; j < nodes.size(); ++j) {
    const DeformationNode& n = graph.nodes()[j];
    const Eigen::Matrix3f R = n.R.cast<float>(), Rit = n.R.inverse().transpose().cast<float>();
    std::memcpy(nodes[j].R, R.data(), sizeof(nodes[j].R));  // column-major, as mat3 in GLSL
    std::memcpy(nodes[j].R_inv_t, Rit.data(), sizeof(nodes[j].R_inv_t));
    for (int i = 0; i < 3; ++i) nodes[j].g[i] = float(n.position[i]), nodes[j].t[i] = float(n.t[i]);
  }
  // Kept between events, with room to grow: a buffer for millions of surfels is not free to allocate.
  if (weight_buffer_.size() < surfels.count)
    weight_buffer_ = gpu::Buffer<L::SurfelNodes>(ctx_, std::min<size_t>(surfels.capacity, surfels.count + surfels.count / 2));
  computeWeights(surfels, graph, weight_buffer_);
  const auto t1 = clock::now();
  gpu::Buffer<L::DeformNode> node_buffer(ctx_, nodes.size(), 0, gpu::Memory::HostVisible);
  node_buffer.upload(nodes);
  const L::DeformParams p{surfels.count, 0};
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    deform_.dispatch(cmd, {surfels.map(), weight_buffer_, node_buffer}, p, divUp(p.count, 256));
    gpu::computeBarrier(cmd);
  }, "loop_deform");
  const auto t2 = clock::now();
  times.weights_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  times.apply_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
  return times;
}

void SurfelDeformer::reactivate(const SurfelStore& surfels, const ModelPrediction& view, const Intrinsics& K,
                                uint32_t time, float depth_window_m) const {
  if (surfels.count == 0) return;
  L::ReactivateParams p{};
  packTransform(view.T_world_camera.inverse(), p.T_camera_world);
  p.fx = float(K.fx), p.fy = float(K.fy), p.cx = float(K.cx), p.cy = float(K.cy);
  p.width = uint32_t(K.width), p.height = uint32_t(K.height);
  p.surfels = surfels.count;
  p.time = time;
  p.depth_window = depth_window_m;
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    reactivate_.dispatch(cmd, {surfels.map(), view.vertex[0]}, p, divUp(p.surfels, 256));
    gpu::computeBarrier(cmd);
  }, "loop_reactivate");
}

LoopCloser::LoopCloser(const gpu::Context& ctx, const FusionConfig& config, const Intrinsics& K)
    : ctx_(ctx),
      config_(config),
      K_(K),
      deformer_(ctx),
      sampler_(ctx),
      to_frame_(ctx, desc(shaders::prediction_to_frame_comp, 6, sizeof(L::ViewTransformParams))),
      key_counter_(ctx),
      key_counts_(ctx, 2, 0, gpu::Memory::HostVisible),
      active_frame_(ctx, K),
      inactive_(ctx, K) {}

std::vector<DeformationConstraint> loopConstraints(const std::vector<GridCell>& cells,
                                                   const Eigen::Isometry3d& correction, uint32_t time,
                                                   uint32_t active_window) {
  std::vector<DeformationConstraint> out;
  for (const GridCell& c : cells) {
    if (c.active && c.active->time <= time && time - c.active->time <= active_window)
      out.push_back({c.active->position, c.active->time, correction * c.active->position});
    if (c.inactive) out.push_back({c.inactive->position, c.inactive->time, c.inactive->position});
  }
  return out;
}

LoopCloser::Result LoopCloser::close(LoopKind kind, SurfelStore& surfels, const ModelPrediction& active,
                                     const Eigen::Isometry3d& T_guess, uint32_t time, const ModelPredictor& predictor,
                                     const Tracker& tracker, std::vector<Eigen::Isometry3d>& trajectory,
                                     std::vector<FernKeyframe>& keyframes, std::optional<double> inactive_bound) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  Result res;
  LoopEvent& ev = res.event;
  auto last = t0;
  auto lap = [&](double& step) {
    const auto now = clock::now();
    step += std::chrono::duration<double, std::milli>(now - last).count();
    last = now;
  };
  bool bound_only = false;  // ev.inactive_fraction is inactive_bound, not the predicted view's
  auto reject = [&](const char* why) {
    ev.kind = LoopKind::None;
    // Each part into its own buffer: an oversized value (a diverged solve) only truncates the note.
    char detail[200], deform[100] = "";
    if (ev.max_constraint_error_m > 0)
      std::snprintf(deform, sizeof(deform), "; correction %.1f mm, worst constraint missed by %.1f mm",
                    1e3 * ev.correction_m, 1e3 * ev.max_constraint_error_m);
    std::snprintf(detail, sizeof(detail), " (inactive view %s%.2f; inliers %.2f; rmse %.1f mm; covariance %.2g%s)",
                  bound_only ? "at most " : "", ev.inactive_fraction, ev.inlier_fraction, 1e3 * ev.rmse_m,
                  ev.covariance, deform);
    ev.rejected = std::string(loopKindName(kind)) + ": " + why + detail;
    ev.ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count();
    return res;
  };
  const Eigen::Isometry3d& T_active = active.T_world_camera;
  if (inactive_bound && *inactive_bound < config_.loop_min_inactive_fraction) {
    bound_only = true;
    ev.inactive_fraction = *inactive_bound;
    lap(ev.cost.inactive);
    return reject("too little of the inactive model in view");
  }
  // The inactive model with the same confidence as the tracking prediction (EF: its confidence
  // threshold for both).
  // Index map first: most checks end at the coverage test.
  // Only the coverage is needed here (8 bytes back, not both maps, in the same submission as the
  // splat); the maps are read only when a deformation needs their surfels.
  const uint32_t npix = uint32_t(K_.width) * uint32_t(K_.height);
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    predictor.record(cmd, surfels, T_guess, time, config_.prediction_min_confidence, inactive_,
                     ModelPredictor::Filter::Inactive, ModelPredictor::Maps::IndexOnly);
    ctx_.markStage(cmd, "count_keys");
    key_counter_.record(cmd, active.index_map, inactive_.index_map, npix, key_counts_);
  }, ModelPredictor::profileLabel(ModelPredictor::Maps::IndexOnly));
  const uint32_t n_active = key_counts_.hostView()[0], n_inactive = key_counts_.hostView()[1];
  lap(ev.cost.inactive);
  ev.inactive_fraction = double(n_inactive) / double(npix);
  if (ev.inactive_fraction < config_.loop_min_inactive_fraction)
    return reject("too little of the inactive model in view");
  predictor.completeMaps(surfels, inactive_);

  // The active view in its camera frame, as the tracker's input frame.
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    int w = K_.width, h = K_.height;
    for (int l = 0; l < kernels::kPyramidLevels; ++l) {
      L::ViewTransformParams p{};
      packTransform(T_active.inverse(), p.T_camera_world);
      p.width = uint32_t(w), p.height = uint32_t(h), p.copy_color = l == 0;
      to_frame_.dispatch(cmd, {active.vertex[l], active.normal[l], active.color, active_frame_.vertex[l],
                               active_frame_.normal[l], active_frame_.color},
                         p, divUp(p.width, 16), divUp(p.height, 16));
      w /= 2, h /= 2;
    }
    gpu::computeBarrier(cmd);
  }, "loop_view");
  // Inliers count against the smaller view: only where both have surface can pixels match, and a
  // revisit seen at its edge overlaps only a third of the image (the tracker's own lost test and
  // loop_min_inlier_fraction then judge the overlap, not the image).
  active_frame_.valid_pixels = uint32_t(std::min(n_active, n_inactive));
  const TrackingResult tr = tracker.run(active_frame_, inactive_, T_guess);
  lap(ev.cost.registration);
  ev.rmse_m = tr.rmse_m;
  ev.inlier_fraction = tr.inlier_fraction;
  ev.covariance = relativePoseCovariance(tr.system.JtJ);
  if (tr.lost) return reject(tr.lost_reason);
  if (tr.inlier_fraction < config_.loop_min_inlier_fraction) return reject("too few inliers");
  if (tr.rmse_m > config_.loop_max_rmse_m) return reject("residual too large");
  if (ev.covariance > config_.loop_max_covariance) return reject("pose covariance too large");

  // correction maps the active model onto the inactive one (world frame).
  const Eigen::Isometry3d correction = tr.T_world_camera * T_active.inverse();
  ev.correction = correction;
  ev.correction_m = correction.translation().norm();
  ev.correction_deg = Eigen::AngleAxisd(correction.linear()).angle() * 180.0 / M_PI;
  ev.kind = kind;
  res.accepted = true;
  res.T_world_camera = tr.T_world_camera;
  if (ev.correction_m >= config_.loop_min_correction_m || ev.correction_deg >= config_.loop_min_correction_deg) {
    // Only the graph's nodes and the surfels under the constraint grid come back from the GPU.
    std::vector<DeformationNode> nodes = sampler_.nodes(surfels, config_.deformation.max_nodes);
    const std::vector<GridCell> cells = sampler_.gridSurfels(
        surfels, active.index_map, inactive_.index_map, ConstraintGrid(K_.width, K_.height, config_.loop_constraint_grid));
    lap(ev.cost.sampling);
    if (nodes.size() <= size_t(kNodesPerPoint)) {
      res.accepted = false;
      return reject("too few surfels for a deformation graph");
    }
    DeformationGraph graph(std::move(nodes), config_.deformation);
    const std::vector<DeformationConstraint> constraints =
        loopConstraints(cells, correction, time, config_.active_window);
    // Every loop, local or global, moves only what was created since the last deforming one,
    // which made the older map consistent. ElasticFusion relaxes the whole graph for a fern
    // match; on a real there-and-back that spread the correction over the way out, which had
    // not drifted, and undid the local loops before it (docs/benchmarks.md, issue #25).
    const DeformationSolve solve = graph.optimise(constraints, last_deformation_);
    lap(ev.cost.solve);
    ev.constraints = uint32_t(solve.constraints);
    ev.graph_nodes = int(graph.nodes().size());
    ev.iterations = solve.iterations;
    ev.max_constraint_error_m = solve.max_constraint_error_m;
    if (!solve.usable || solve.constraints == 0 || solve.max_constraint_error_m > config_.loop_max_constraint_error_m) {
      res.accepted = false;
      return reject("deformation misses its constraints");
    }
    const SurfelDeformer::Times times = deformer_.apply(surfels, graph);
    ev.cost.weights = times.weights_ms, ev.cost.apply = times.apply_ms;
    last = clock::now();
    const CameraView view{K_, config_.depth_cutoff_m, config_.active_window};
    for (size_t t = 0; t < trajectory.size(); ++t) trajectory[t] = graph.deformPose(trajectory[t], uint32_t(t), view);
    for (FernKeyframe& k : keyframes) k.T_world_camera = graph.deformPose(k.T_world_camera, k.time, view);
    lap(ev.cost.poses);
    ev.deformed = true;
    last_deformation_ = time;
  }
  // The inactive surfels were pinned, so the view predicted at T_guess still matches them.
  deformer_.reactivate(surfels, inactive_, K_, time, config_.fuse_depth_window_m);
  lap(ev.cost.reactivate);
  ev.ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count();
  return res;
}

}  // namespace vklabel::fusion
