#pragma once
// Nearest-neighbour search over 3-D points: a KD-tree from nanoflann (Blanco & Rai 2014), the one
// the project standardises on (libnanoflann-dev), behind a small interface so no other file
// depends on its version-specific API.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

namespace vklabel::align {

class PointIndex {
 public:
  PointIndex();
  explicit PointIndex(std::vector<Eigen::Vector3f> points);
  ~PointIndex();
  PointIndex(PointIndex&&) noexcept;
  PointIndex& operator=(PointIndex&&) noexcept;

  // Index of the nearest point within max_distance (and its squared distance), or -1. The bound
  // prunes the search, so a query with nothing near is cheaper than an unbounded one.
  int64_t nearest(const Eigen::Vector3f& q, float max_distance, float* squared_distance = nullptr) const;
  // The k nearest points, nearest first, into *out (cleared; fewer when the index is smaller).
  void nearestK(const Eigen::Vector3f& q, size_t k, std::vector<uint32_t>* out) const;
  // All points within radius of q (unsorted), appended to *out after clearing it.
  void withinRadius(const Eigen::Vector3f& q, float radius, std::vector<uint32_t>* out) const;

  const std::vector<Eigen::Vector3f>& points() const;
  size_t size() const { return points().size(); }
  bool empty() const { return points().empty(); }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vklabel::align
