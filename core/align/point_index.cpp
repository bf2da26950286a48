#include "core/align/point_index.h"

#include <limits>
#include <nanoflann.hpp>

namespace vklabel::align {

namespace {

struct Dataset {
  std::vector<Eigen::Vector3f> points;
  size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(size_t i, size_t dim) const { return points[i][int(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Dataset>, Dataset, 3, uint32_t>;

// Single nearest neighbour with an initial bound: nanoflann prunes every branch farther than
// worstDist(), so starting at max_distance^2 skips most of the tree for far queries.
class NearestWithin {
 public:
  using DistanceType = float;
  using IndexType = uint32_t;
  explicit NearestWithin(float max_d2) : best_(max_d2) {}
  bool addPoint(float d2, uint32_t index) {
    if (d2 < best_) best_ = d2, index_ = int64_t(index);
    return true;
  }
  float worstDist() const { return best_; }
  bool full() const { return true; }
  size_t size() const { return index_ < 0 ? 0 : 1; }
  int64_t index() const { return index_; }

 private:
  float best_;
  int64_t index_ = -1;
};

class CollectWithin {
 public:
  using DistanceType = float;
  using IndexType = uint32_t;
  CollectWithin(float r2, std::vector<uint32_t>* out) : r2_(r2), out_(out) {}
  bool addPoint(float d2, uint32_t index) {
    if (d2 < r2_) out_->push_back(index);
    return true;
  }
  float worstDist() const { return r2_; }
  bool full() const { return true; }
  size_t size() const { return out_->size(); }

 private:
  float r2_;
  std::vector<uint32_t>* out_;
};

#if NANOFLANN_VERSION >= 0x150
using SearchParams = nanoflann::SearchParameters;
#else
using SearchParams = nanoflann::SearchParams;
#endif

}  // namespace

struct PointIndex::Impl {
  Dataset data;
  Tree tree;
  explicit Impl(std::vector<Eigen::Vector3f> p)
      : data{std::move(p)}, tree(3, data, nanoflann::KDTreeSingleIndexAdaptorParams(12)) {
    if (!data.points.empty()) tree.buildIndex();
  }
};

PointIndex::PointIndex() : PointIndex(std::vector<Eigen::Vector3f>{}) {}
PointIndex::PointIndex(std::vector<Eigen::Vector3f> points) : impl_(std::make_unique<Impl>(std::move(points))) {}
PointIndex::~PointIndex() = default;
PointIndex::PointIndex(PointIndex&&) noexcept = default;
PointIndex& PointIndex::operator=(PointIndex&&) noexcept = default;

const std::vector<Eigen::Vector3f>& PointIndex::points() const { return impl_->data.points; }

int64_t PointIndex::nearest(const Eigen::Vector3f& q, float max_distance, float* squared_distance) const {
  if (impl_->data.points.empty()) return -1;
  NearestWithin result(max_distance * max_distance);
  impl_->tree.findNeighbors(result, q.data(), SearchParams());
  if (squared_distance) *squared_distance = result.worstDist();
  return result.index();
}

void PointIndex::nearestK(const Eigen::Vector3f& q, size_t k, std::vector<uint32_t>* out) const {
  out->assign(std::min(k, impl_->data.points.size()), 0);
  if (out->empty()) return;
  std::vector<float> d2(out->size());
  nanoflann::KNNResultSet<float, uint32_t> result(out->size());
  result.init(out->data(), d2.data());
  impl_->tree.findNeighbors(result, q.data(), SearchParams());
  out->resize(result.size());
}

void PointIndex::withinRadius(const Eigen::Vector3f& q, float radius, std::vector<uint32_t>* out) const {
  out->clear();
  if (impl_->data.points.empty()) return;
  CollectWithin result(radius * radius, out);
  impl_->tree.findNeighbors(result, q.data(), SearchParams());
}

}  // namespace vklabel::align
