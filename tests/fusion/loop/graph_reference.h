#pragma once
// CPU references of the loop-closure kernels that read the map for a deformation graph
// (core/fusion/loop/graph_sampler.h), for the tests only.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/fusion/layout.h"
#include "core/fusion/loop/deformation_graph.h"
#include "core/fusion/loop/graph_sampler.h"
#include "core/fusion/maps.h"

namespace vklabel::test {

// graph_node_sample.comp: the points of nodeSampleRanks(size, max_nodes) in the points ordered
// by (creation time, x, y, z), coordinates compared as the shader's order-preserving bits (so
// -0 comes before +0). Points in any order.
std::vector<fusion::DeformationNode> sampleNodesReference(const std::vector<Eigen::Vector3f>& positions,
                                                          const std::vector<uint32_t>& times, int max_nodes = 256);

// A graph on those nodes (what the tests of the graph itself build on).
fusion::DeformationGraph graphOf(const std::vector<Eigen::Vector3f>& positions, const std::vector<uint32_t>& times,
                                 const fusion::DeformationConfig& config = {});

// graph_constraint_gather.comp: the surfels of `map` under the grid's pixels of the two index maps.
std::vector<fusion::GridCell> gridSurfelsReference(const std::vector<fusion::layout::Surfel>& map,
                                                   const std::vector<uint32_t>& active_ids,
                                                   const std::vector<uint32_t>& inactive_ids,
                                                   const fusion::ConstraintGrid& grid);

// The surfels of the store's current buffer, in buffer order.
std::vector<fusion::layout::Surfel> downloadSurfels(const fusion::SurfelStore& surfels);

}  // namespace vklabel::test
