// The GPU reads of the map for a deformation graph (core/fusion/loop/graph_sampler.h) against
// their CPU references (graph_reference.h): node sampling and the constraint grid's surfels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <iterator>
#include <tuple>
#include <random>

#include "core/fusion/loop/graph_sampler.h"
#include "tests/fusion/loop/graph_reference.h"
#include "core/types/error.h"
#include "tests/support/gpu_fixture.h"

namespace vklabel {
namespace {

namespace L = fusion::layout;
using GraphSamplerTest = test::GpuTest;

// A map in creation order as fusion leaves it: frames of very different sizes (a first frame
// that holds many nodes' ranks, frames of one surfel), each frame's surfels in any order, with
// repeated positions, negative coordinates and both zeros.
std::vector<L::Surfel> mapInCreationOrder(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(-2.0f, 2.0f);
  std::vector<L::Surfel> map;
  const int sizes[] = {6000, 1, 1, 2500, 0, 40, 1, 3000, 7, 1200, 2, 900, 4000};
  for (uint32_t t = 0; t < std::size(sizes); ++t) {
    const size_t begin = map.size();
    for (int i = 0; i < sizes[t]; ++i) {
      L::Surfel s{coord(rng), coord(rng), coord(rng), 0x3c003c00u, 0, 0, t, t};
      if (i % 97 == 5) s.x = (i % 2) ? -0.0f : 0.0f;          // ties on x, then decided by y and z
      if (i % 131 == 7 && i > 0) s = map[map.size() - 1];     // the same point twice
      if (i % 53 == 3) s.x = map.empty() ? s.x : map.back().x;  // ties on x only
      map.push_back(s);
    }
    std::shuffle(map.begin() + long(begin), map.end(), rng);
  }
  return map;
}

fusion::SurfelStore storeOf(const gpu::Context& ctx, const std::vector<L::Surfel>& map) {
  fusion::SurfelStore store(ctx, uint32_t(map.size()) + 16);
  store.current = 1;  // the sampler reads the store's current buffer, whichever it is
  store.buffers[store.current].uploadBytes(map.data(), map.size() * sizeof(L::Surfel));
  store.count = uint32_t(map.size());
  return store;
}

void splitMap(const std::vector<L::Surfel>& map, std::vector<Eigen::Vector3f>& positions,
              std::vector<uint32_t>& times) {
  for (const L::Surfel& s : map) positions.push_back({s.x, s.y, s.z}), times.push_back(s.init_time);
}

TEST(NodeSampleRanks, EvenlySpacedAndAllPointsWhenFew) {
  EXPECT_EQ(fusion::nodeSampleRanks(10, 256), (std::vector<uint32_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_EQ(fusion::nodeSampleRanks(100, 4), (std::vector<uint32_t>{12, 37, 62, 87}));
  EXPECT_TRUE(fusion::nodeSampleRanks(0, 256).empty());
  const auto big = fusion::nodeSampleRanks(60'000'000u, 256);  // (2k + 1) n overflows 32 bits
  ASSERT_EQ(big.size(), 256u);
  EXPECT_EQ(big.back(), 59'882'812u);
}

TEST_F(GraphSamplerTest, GpuNodesMatchTheCpuReferenceWhateverTheOrderWithinAFrame) {
  const fusion::GraphSampler sampler(ctx());
  std::vector<L::Surfel> map = mapInCreationOrder(1);
  std::vector<Eigen::Vector3f> positions;
  std::vector<uint32_t> times;
  splitMap(map, positions, times);
  for (int max_nodes : {256, 17}) {
    SCOPED_TRACE("max_nodes " + std::to_string(max_nodes));
    const auto want = test::sampleNodesReference(positions, times, max_nodes);
    const auto got = sampler.nodes(storeOf(ctx(), map), max_nodes);
    ASSERT_EQ(got.size(), want.size());
    size_t distinct_times = 1;
    for (size_t k = 0; k < got.size(); ++k) {
      EXPECT_EQ(got[k].position, want[k].position) << "node " << k;
      EXPECT_EQ(got[k].time, want[k].time) << "node " << k;
      distinct_times += k > 0 && got[k].time != got[k - 1].time;
    }
    EXPECT_GT(distinct_times, 4u) << "the nodes span the frames";
    EXPECT_LT(distinct_times, got.size()) << "several nodes come from one frame (the radix select)";
  }
  // Reordering the surfels within each frame (appends come in any order) gives the same nodes.
  std::mt19937 rng(9);
  std::vector<L::Surfel> reordered = map;
  for (size_t begin = 0; begin < reordered.size();) {
    size_t end = begin;
    while (end < reordered.size() && reordered[end].init_time == reordered[begin].init_time) ++end;
    std::shuffle(reordered.begin() + long(begin), reordered.begin() + long(end), rng);
    begin = end;
  }
  ASSERT_NE(std::memcmp(map.data(), reordered.data(), map.size() * sizeof(L::Surfel)), 0);
  const auto a = sampler.nodes(storeOf(ctx(), map), 256), b = sampler.nodes(storeOf(ctx(), reordered), 256);
  for (size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k].position, b[k].position) << "node " << k;
  // Fewer surfels than nodes: every surfel is a node.
  const std::vector<L::Surfel> few(map.begin() + 6000, map.begin() + 6102);  // frames 1 and 2, 100 of frame 3
  std::vector<Eigen::Vector3f> few_positions;
  std::vector<uint32_t> few_times;
  splitMap(few, few_positions, few_times);
  const auto few_nodes = sampler.nodes(storeOf(ctx(), few), 256);
  const auto few_want = test::sampleNodesReference(few_positions, few_times, 256);
  ASSERT_EQ(few_nodes.size(), few.size());
  for (size_t k = 0; k < few_nodes.size(); ++k) EXPECT_EQ(few_nodes[k].position, few_want[k].position) << "node " << k;
  EXPECT_THROW(sampler.nodes(storeOf(ctx(), few), 70000), Error) << "one workgroup per node: at most 65535";
}

TEST_F(GraphSamplerTest, GridSurfelsMatchTheCpuReference) {
  const fusion::GraphSampler sampler(ctx());
  const std::vector<L::Surfel> map = mapInCreationOrder(2);
  const fusion::SurfelStore store = storeOf(ctx(), map);
  std::mt19937 rng(4);
  for (auto [w, h, across] : {std::tuple{160, 120, 32}, std::tuple{37, 23, 8}, std::tuple{20, 10, 64}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    const fusion::ConstraintGrid grid(w, h, across);
    std::vector<uint32_t> active(size_t(w) * size_t(h)), inactive(active.size());
    std::uniform_int_distribution<uint32_t> id(0, uint32_t(map.size()) + 50);  // some ids past the map
    for (size_t i = 0; i < active.size(); ++i) {
      active[i] = i % 5 == 0 ? VKL_EMPTY_KEY : id(rng);
      inactive[i] = i % 3 == 0 ? VKL_EMPTY_KEY : id(rng);
    }
    gpu::Buffer<uint32_t> active_buffer(ctx(), active.size()), inactive_buffer(ctx(), inactive.size());
    active_buffer.upload(active), inactive_buffer.upload(inactive);
    const auto got = sampler.gridSurfels(store, active_buffer, inactive_buffer, grid);
    const auto want = test::gridSurfelsReference(map, active, inactive, grid);
    ASSERT_EQ(got.size(), want.size());
    ASSERT_EQ(got.size(), size_t(grid.columns() * grid.rows()));
    size_t valid = 0;
    for (size_t c = 0; c < got.size(); ++c)
      for (const auto& [g, r] : {std::pair{got[c].active, want[c].active}, std::pair{got[c].inactive, want[c].inactive}}) {
        ASSERT_EQ(g.has_value(), r.has_value()) << "cell " << c;
        if (!g) continue;
        ++valid;
        EXPECT_EQ(g->position, r->position) << "cell " << c;
        EXPECT_EQ(g->time, r->time) << "cell " << c;
      }
    EXPECT_GT(valid, got.size()) << "most cells hold surfels";
    const size_t last = grid.pixel(got.size() - 1);
    EXPECT_LT(last % size_t(w), size_t(w));
    EXPECT_LT(last / size_t(w), size_t(h)) << "the grid stays inside the image";
  }
  EXPECT_THROW(sampler.gridSurfels(store, gpu::Buffer<uint32_t>(ctx(), 10), gpu::Buffer<uint32_t>(ctx(), 10),
                                   fusion::ConstraintGrid(16, 16, 4)),
               Error);
}

}  // namespace
}  // namespace vklabel
