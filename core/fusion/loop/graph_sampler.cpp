#include "core/fusion/loop/graph_sampler.h"

#include <algorithm>

#include "core/fusion/detail/pipeline_desc.h"
#include "core/fusion/shaders.h"
#include "core/gpu/context.h"
#include "core/types/error.h"

namespace vklabel::fusion {

namespace L = fusion::layout;
using gpu::divUp;

ConstraintGrid::ConstraintGrid(int w, int h, int cells_across)
    : width(w), height(h), step(std::max(1, w / std::max(1, cells_across))) {}

int ConstraintGrid::columns() const { return width > step / 2 ? (width - step / 2 + step - 1) / step : 0; }
int ConstraintGrid::rows() const { return height > step / 2 ? (height - step / 2 + step - 1) / step : 0; }

size_t ConstraintGrid::pixel(size_t cell) const {
  const size_t u = size_t(step / 2) + (cell % size_t(columns())) * size_t(step);
  const size_t v = size_t(step / 2) + (cell / size_t(columns())) * size_t(step);
  return v * size_t(width) + u;
}

GraphSampler::GraphSampler(const gpu::Context& ctx)
    : ctx_(ctx),
      sample_(ctx, desc(shaders::graph_node_sample_comp, 3, sizeof(L::NodeSampleParams))),
      gather_(ctx, desc(shaders::graph_constraint_gather_comp, 4, sizeof(L::ConstraintGatherParams))) {}

std::vector<DeformationNode> GraphSampler::nodes(const SurfelStore& surfels, int max_nodes) const {
  VKL_CHECK(max_nodes <= 65535) << "deformation_max_nodes " << max_nodes
                                 << ": at most 65535 (one GPU workgroup per node); ElasticFusion-sized graphs use a few hundred";
  const std::vector<uint32_t> ranks = nodeSampleRanks(surfels.count, max_nodes);
  if (ranks.empty()) return {};
  gpu::Buffer<uint32_t> rank_buffer(ctx_, ranks.size(), 0, gpu::Memory::HostVisible);
  gpu::Buffer<L::NodePoint> out(ctx_, ranks.size(), 0, gpu::Memory::HostVisible);
  rank_buffer.upload(ranks);
  const L::NodeSampleParams p{surfels.count, uint32_t(ranks.size())};
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    sample_.dispatch(cmd, {surfels.map(), rank_buffer, out}, p, p.nodes);
    gpu::computeBarrier(cmd);
  }, "loop_graph_nodes");
  std::vector<DeformationNode> nodes(ranks.size());
  const std::vector<L::NodePoint> points = out.download();
  for (size_t k = 0; k < points.size(); ++k) {
    nodes[k].position = Eigen::Vector3d(points[k].x, points[k].y, points[k].z);
    nodes[k].time = points[k].time;
  }
  return nodes;
}

std::vector<GridCell> GraphSampler::gridSurfels(const SurfelStore& surfels, const gpu::Buffer<uint32_t>& active_ids,
                                                const gpu::Buffer<uint32_t>& inactive_ids,
                                                const ConstraintGrid& grid) const {
  const size_t cells = size_t(grid.columns()) * size_t(grid.rows());
  const size_t pixels = size_t(grid.width) * size_t(grid.height);
  VKL_CHECK(active_ids.size() >= pixels && inactive_ids.size() >= pixels)
      << "loop constraint grid: index maps of " << active_ids.size() << " and " << inactive_ids.size()
      << " pixels for a " << grid.width << "x" << grid.height << " grid";
  if (cells == 0) return {};
  gpu::Buffer<L::NodePoint> out(ctx_, 2 * cells, 0, gpu::Memory::HostVisible);
  const L::ConstraintGatherParams p{uint32_t(grid.width), uint32_t(grid.step), uint32_t(grid.columns()),
                                    uint32_t(cells), surfels.count, 0};
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    gather_.dispatch(cmd, {surfels.map(), active_ids, inactive_ids, out}, p, divUp(p.cells, 64));
    gpu::computeBarrier(cmd);
  }, "loop_constraint_gather");
  const std::vector<L::NodePoint> points = out.download();
  std::vector<GridCell> result(cells);
  auto anchor = [](const L::NodePoint& q) -> std::optional<SurfelAnchor> {
    if (q.time == VKL_EMPTY_KEY) return std::nullopt;
    return SurfelAnchor{Eigen::Vector3d(q.x, q.y, q.z), q.time};
  };
  for (size_t c = 0; c < cells; ++c) result[c] = {anchor(points[2 * c]), anchor(points[2 * c + 1])};
  return result;
}

}  // namespace vklabel::fusion
