#include "tests/fusion/loop/graph_reference.h"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <tuple>

#include "core/types/error.h"

namespace vklabel::test {

namespace {

uint32_t orderedBits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof(u));
  return (u & 0x80000000u) ? ~u : u | 0x80000000u;
}

}  // namespace

std::vector<fusion::DeformationNode> sampleNodesReference(const std::vector<Eigen::Vector3f>& positions,
                                                          const std::vector<uint32_t>& times, int max_nodes) {
  VKL_CHECK(positions.size() == times.size()) << positions.size() << " positions, " << times.size() << " times";
  std::vector<uint32_t> order(positions.size());
  std::iota(order.begin(), order.end(), 0u);
  auto key = [&](uint32_t i) {
    const Eigen::Vector3f& p = positions[i];
    return std::make_tuple(times[i], orderedBits(p.x()), orderedBits(p.y()), orderedBits(p.z()));
  };
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return key(a) < key(b); });
  std::vector<fusion::DeformationNode> nodes;
  for (uint32_t rank : fusion::nodeSampleRanks(uint32_t(positions.size()), max_nodes)) {
    fusion::DeformationNode n;
    n.position = positions[order[rank]].cast<double>();
    n.time = times[order[rank]];
    nodes.push_back(n);
  }
  return nodes;
}

fusion::DeformationGraph graphOf(const std::vector<Eigen::Vector3f>& positions, const std::vector<uint32_t>& times,
                                 const fusion::DeformationConfig& config) {
  return fusion::DeformationGraph(sampleNodesReference(positions, times, config.max_nodes), config);
}

std::vector<fusion::GridCell> gridSurfelsReference(const std::vector<fusion::layout::Surfel>& map,
                                                   const std::vector<uint32_t>& active_ids,
                                                   const std::vector<uint32_t>& inactive_ids,
                                                   const fusion::ConstraintGrid& grid) {
  auto anchor = [&](uint32_t id) -> std::optional<fusion::SurfelAnchor> {
    if (id == VKL_EMPTY_KEY || id >= map.size()) return std::nullopt;
    return fusion::SurfelAnchor{Eigen::Vector3d(map[id].x, map[id].y, map[id].z), map[id].init_time};
  };
  std::vector<fusion::GridCell> cells(size_t(grid.columns()) * size_t(grid.rows()));
  for (size_t c = 0; c < cells.size(); ++c)
    cells[c] = {anchor(active_ids[grid.pixel(c)]), anchor(inactive_ids[grid.pixel(c)])};
  return cells;
}

std::vector<fusion::layout::Surfel> downloadSurfels(const fusion::SurfelStore& surfels) {
  std::vector<fusion::layout::Surfel> raw(surfels.count);
  if (!raw.empty()) surfels.map().downloadBytes(raw.data(), raw.size() * sizeof(raw[0]));
  return raw;
}

}  // namespace vklabel::test
