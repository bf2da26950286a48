#include "core/mesh/geometry.h"

#include <algorithm>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <unordered_map>

#include "core/mesh/detail/helpers.h"

namespace vklabel::mesh {

MeshBounds bounds(const Mesh& mesh) {
  MeshBounds b;
  if (mesh.positions.empty()) return b;
  b.min = b.max = mesh.positions.front();
  for (const Eigen::Vector3f& p : mesh.positions) {
    b.min = b.min.cwiseMin(p);
    b.max = b.max.cwiseMax(p);
  }
  return b;
}

double surfaceArea(const Mesh& mesh) {
  double area = 0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.positions[size_t(t[0])].cast<double>();
    const Eigen::Vector3d b = mesh.positions[size_t(t[1])].cast<double>();
    const Eigen::Vector3d c = mesh.positions[size_t(t[2])].cast<double>();
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

namespace {

// Per vertex, the index of its distinct position (bitwise-identical positions welded); `count`
// receives the number of distinct positions.
std::vector<int> weldedPositions(const Mesh& mesh, size_t& count) {
  std::unordered_map<detail::PositionKey, int, detail::PositionKeyHash> group_of;
  group_of.reserve(mesh.positions.size());
  std::vector<int> group(mesh.positions.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i)
    group[i] = group_of.try_emplace(detail::PositionKey(mesh.positions[i]), int(group_of.size())).first->second;
  count = group_of.size();
  return group;
}

}  // namespace

Mesh weldPositions(const Mesh& mesh) {
  size_t count = 0;
  const std::vector<int> id = weldedPositions(mesh, count);
  Mesh out;
  out.name = mesh.name;
  out.positions.resize(count);
  for (size_t i = 0; i < mesh.positions.size(); ++i) out.positions[size_t(id[i])] = mesh.positions[i];
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3i w(id[size_t(t[0])], id[size_t(t[1])], id[size_t(t[2])]);
    if (w[0] != w[1] && w[1] != w[2] && w[2] != w[0]) out.triangles.push_back(w);
  }
  return out;
}

bool isClosedAndOutward(const Mesh& mesh) {
  if (mesh.triangles.empty()) return false;
  size_t count = 0;
  const std::vector<int> id = weldedPositions(mesh, count);
  // Directed edge (a, b) -> times used; closed and consistent: each used once, its reverse once.
  std::unordered_map<uint64_t, int> uses;
  uses.reserve(mesh.triangles.size() * 3);
  auto key = [](int a, int b) { return (uint64_t(uint32_t(a)) << 32) | uint32_t(b); };
  double volume6 = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const int w[3] = {id[size_t(t[0])], id[size_t(t[1])], id[size_t(t[2])]};
    if (w[0] == w[1] || w[1] == w[2] || w[2] == w[0]) continue;  // no area (a sphere's pole): no fragments
    for (int k = 0; k < 3; ++k)
      if (++uses[key(w[k], w[(k + 1) % 3])] > 1) return false;
    const Eigen::Vector3d a = mesh.positions[size_t(t[0])].cast<double>();
    const Eigen::Vector3d b = mesh.positions[size_t(t[1])].cast<double>();
    const Eigen::Vector3d c = mesh.positions[size_t(t[2])].cast<double>();
    volume6 += a.dot(b.cross(c));
  }
  for (const auto& edge : uses)
    if (!uses.contains((edge.first << 32) | (edge.first >> 32))) return false;
  return volume6 > 0.0;
}

namespace detail {

std::vector<Eigen::Vector3f> areaWeightedNormals(const Mesh& mesh) {
  // Accumulate per distinct position: the cross product's length is twice the triangle area, so
  // summing unnormalised cross products is the area weighting.
  size_t count = 0;
  const std::vector<int> group = weldedPositions(mesh, count);
  std::vector<Eigen::Vector3d> sum(count, Eigen::Vector3d::Zero());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.positions[size_t(t[0])].cast<double>();
    const Eigen::Vector3d b = mesh.positions[size_t(t[1])].cast<double>();
    const Eigen::Vector3d c = mesh.positions[size_t(t[2])].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) sum[size_t(group[size_t(t[k])])] += n;
  }
  std::vector<Eigen::Vector3f> normals(mesh.positions.size());
  for (size_t i = 0; i < normals.size(); ++i) {
    const Eigen::Vector3d& s = sum[size_t(group[i])];
    const double len = s.norm();
    // A vertex on no (non-degenerate) triangle still needs a unit normal; +z is as good as any.
    normals[i] = len > 0 ? Eigen::Vector3f((s / len).cast<float>()) : Eigen::Vector3f::UnitZ();
  }
  return normals;
}

}  // namespace detail

void computeVertexNormals(Mesh& mesh) { mesh.normals = detail::areaWeightedNormals(mesh); }

namespace {

// Exact farthest pair by branch and bound over a kd-tree: a pair of boxes is opened only while the
// largest distance between them could beat the best pair found so far.
class FarthestPair {
 public:
  explicit FarthestPair(const std::vector<Eigen::Vector3f>& positions) {
    points_.reserve(positions.size());
    for (const Eigen::Vector3f& p : positions) points_.push_back(p.cast<double>());
    nodes_.reserve(2 * points_.size() / kLeafSize + 2);
    build(0, points_.size());
    best2_ = initialGuess();
  }

  double distance() {
    search(0, 0);
    return std::sqrt(best2_);
  }

 private:
  static constexpr size_t kLeafSize = 8;
  struct Node {
    Eigen::Vector3d min, max;
    size_t begin, end;
    int left = -1, right = -1;
  };

  int build(size_t begin, size_t end) {
    const int id = int(nodes_.size());
    nodes_.push_back(Node{points_[begin], points_[begin], begin, end});
    Node node = nodes_.back();
    for (size_t i = begin; i < end; ++i) {
      node.min = node.min.cwiseMin(points_[i]);
      node.max = node.max.cwiseMax(points_[i]);
    }
    if (end - begin > kLeafSize) {
      int axis;
      (node.max - node.min).maxCoeff(&axis);
      const size_t mid = begin + (end - begin) / 2;
      std::nth_element(points_.begin() + long(begin), points_.begin() + long(mid), points_.begin() + long(end),
                       [axis](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a[axis] < b[axis]; });
      node.left = build(begin, mid);
      node.right = build(mid, end);
    }
    nodes_[size_t(id)] = node;
    return id;
  }

  // Two sweeps of "farthest point from here": usually the answer or very close, which makes the
  // pruning bound tight from the start.
  double initialGuess() const {
    size_t a = 0;
    double d2 = 0;
    for (int sweep = 0; sweep < 2; ++sweep) {
      size_t far = a;
      double far2 = 0;
      for (size_t i = 0; i < points_.size(); ++i) {
        const double di = (points_[i] - points_[a]).squaredNorm();
        if (di > far2) far2 = di, far = i;
      }
      a = far;
      d2 = far2;
    }
    return d2;
  }

  double maxDistance2(const Node& a, const Node& b) const {
    return (a.max - b.min).cwiseAbs().cwiseMax((b.max - a.min).cwiseAbs()).squaredNorm();
  }

  void search(int ia, int ib) {
    const Node& a = nodes_[size_t(ia)];
    const Node& b = nodes_[size_t(ib)];
    if (maxDistance2(a, b) <= best2_) return;
    if (a.left < 0 && b.left < 0) {
      for (size_t i = a.begin; i < a.end; ++i)
        for (size_t j = ia == ib ? i + 1 : b.begin; j < b.end; ++j)
          best2_ = std::max(best2_, (points_[i] - points_[j]).squaredNorm());
      return;
    }
    if (ia == ib) {
      search(a.left, a.right);  // the cross pair holds the farthest points most often
      search(a.left, a.left);
      search(a.right, a.right);
      return;
    }
    // Open the larger box (or the one that is not a leaf), farther child first.
    const bool open_a = b.left < 0 || (a.left >= 0 && (a.max - a.min).squaredNorm() >= (b.max - b.min).squaredNorm());
    const int keep = open_a ? ib : ia;
    int first = open_a ? a.left : b.left, second = open_a ? a.right : b.right;
    const Node& k = nodes_[size_t(keep)];
    if (maxDistance2(nodes_[size_t(second)], k) > maxDistance2(nodes_[size_t(first)], k)) std::swap(first, second);
    search(first, keep);
    search(second, keep);
  }

  std::vector<Eigen::Vector3d> points_;
  std::vector<Node> nodes_;
  double best2_ = 0;
};

}  // namespace

double diameter(const Mesh& mesh) {
  if (mesh.positions.size() < 2) return 0;
  return FarthestPair(mesh.positions).distance();
}

std::optional<std::string> unitWarning(const Mesh& mesh) {
  const double diagonal = double(bounds(mesh).extent().norm());
  const auto fixed = [](double v, int digits) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return std::string(buf);
  };
  const std::string name = "mesh '" + (mesh.name.empty() ? std::string("?") : mesh.name) + "'";
  if (diagonal > 3.0)
    return name + " looks like millimetres (bounding-box diagonal " + fixed(diagonal, 1) +
           " m); vklabel meshes are metres: scale by 0.001";
  if (diagonal < 0.005)
    return name + " is tiny (bounding-box diagonal " + fixed(diagonal * 1000, 2) +
           " mm); vklabel meshes are metres: was it scaled twice?";
  return std::nullopt;
}

}  // namespace vklabel::mesh
