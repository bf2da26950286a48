#pragma once
// What a loop event reads of the GPU map for its deformation graph, without downloading the map
// (ElasticFusion samples its graph from the map and reads the constraint points from its index
// maps): the graph's nodes (graph_node_sample.comp) and the surfels under the constraint grid of
// the two views (graph_constraint_gather.comp). Both come back as a few kilobytes.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/fusion/layout.h"
#include "core/fusion/loop/deformation_graph.h"
#include "core/fusion/maps.h"
#include "core/gpu/pipeline.h"

namespace vklabel::fusion {

// A surfel's position (world frame) and creation frame, as a constraint needs it.
struct SurfelAnchor {
  Eigen::Vector3d position;
  uint32_t time = 0;
};

// The constraint grid over a width x height view: cells `step` pixels apart, the first centred at
// step / 2 (row-major cells).
struct ConstraintGrid {
  int width = 0, height = 0, step = 1;
  ConstraintGrid(int width, int height, int cells_across);
  int columns() const;
  int rows() const;
  size_t pixel(size_t cell) const;  // index into a width x height map
};

// Per grid cell, the surfel each view's index map holds there (none: no surface).
struct GridCell {
  std::optional<SurfelAnchor> active, inactive;
};

class GraphSampler {
 public:
  explicit GraphSampler(const gpu::Context& ctx);
  // min(max_nodes, surfels.count) nodes, in creation-time order: the surfels of the ranks
  // nodeSampleRanks gives in (creation time, x, y, z) order. The map must be in creation order
  // (fusion keeps it so).
  std::vector<DeformationNode> nodes(const SurfelStore& surfels, int max_nodes) const;
  // The surfels under `grid` in the two index maps (VKL_EMPTY_KEY: no surfel).
  std::vector<GridCell> gridSurfels(const SurfelStore& surfels, const gpu::Buffer<uint32_t>& active_ids,
                                    const gpu::Buffer<uint32_t>& inactive_ids, const ConstraintGrid& grid) const;

 private:
  const gpu::Context& ctx_;
  gpu::ComputePipeline sample_, gather_;
};

}  // namespace vklabel::fusion
