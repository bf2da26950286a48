#include "core/eval/mesh_metrics.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>

#include "core/eval/map_metrics.h"
#include "core/types/error.h"

namespace vklabel::eval {

namespace {

struct Vertices {
  const std::vector<Eigen::Vector3f>* points;
  size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(size_t i, size_t dim) const { return (*points)[i][int(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Vertices>, Vertices, 3, uint32_t>;

// Ericson, Real-Time Collision Detection, 5.1.5: the closest point of triangle abc to p.
Eigen::Vector3f closestOnTriangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                                  const Eigen::Vector3f& c) {
  const Eigen::Vector3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const float denom = 1.0f / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Distances of `queries` to the surface of `mesh`.
class SurfaceDistance {
 public:
  explicit SurfaceDistance(const Mesh& m) : mesh_(m), cloud_{&m.positions}, tree_(3, cloud_, {10}) {
    tree_.buildIndex();
    first_.assign(m.positions.size() + 1, 0);
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k) ++first_[size_t(t[k]) + 1];
    for (size_t i = 1; i < first_.size(); ++i) first_[i] += first_[i - 1];
    incident_.resize(first_.back());
    std::vector<uint32_t> fill(first_.begin(), first_.end() - 1);
    for (uint32_t t = 0; t < m.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) incident_[fill[size_t(m.triangles[t][k])]++] = t;
  }
  double operator()(const Eigen::Vector3f& q) const {
    constexpr size_t kNearest = 8;
    uint32_t index[kNearest];
    float d2[kNearest];
    const size_t n = tree_.knnSearch(q.data(), kNearest, index, d2);
    float best = n ? std::sqrt(d2[0]) : INFINITY;  // the nearest vertex bounds the distance
    for (size_t i = 0; i < n; ++i)
      for (uint32_t k = first_[index[i]]; k < first_[index[i] + 1]; ++k) {
        const Eigen::Vector3i& t = mesh_.triangles[incident_[k]];
        const Eigen::Vector3f c =
            closestOnTriangle(q, mesh_.positions[size_t(t[0])], mesh_.positions[size_t(t[1])], mesh_.positions[size_t(t[2])]);
        best = std::min(best, (q - c).norm());
      }
    return best;
  }

 private:
  const Mesh& mesh_;
  Vertices cloud_;
  Tree tree_;
  std::vector<uint32_t> first_, incident_;  // per vertex its triangles (CSR)
};

}  // namespace

void addDepthSurface(Mesh& s, const ImageF32& depth, const Intrinsics& K, const Eigen::Isometry3d& T_world_camera,
                     const TrueSurfaceOptions& o) {
  const int step = std::max(1, o.pixel_stride);
  const int cols = (depth.width + step - 1) / step, rows = (depth.height + step - 1) / step;
  std::vector<int> index(size_t(cols) * rows, -1);
  const Eigen::Isometry3f T = T_world_camera.cast<float>();
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const int u = c * step, v = r * step;
      const float d = depth.at(u, v);
      if (!(d >= o.min_depth_m && d <= o.max_depth_m)) continue;
      index[size_t(r) * cols + c] = int(s.positions.size());
      s.positions.push_back(T * Eigen::Vector3f(float((u - K.cx) / K.fx) * d, float((v - K.cy) / K.fy) * d, d));
    }
  auto at = [&](int c, int r) { return index[size_t(r) * cols + c]; };
  auto z = [&](int c, int r) { return depth.at(c * step, r * step); };
  for (int r = 0; r + 1 < rows; ++r)
    for (int c = 0; c + 1 < cols; ++c) {
      const int a = at(c, r), b = at(c + 1, r), e = at(c, r + 1), f = at(c + 1, r + 1);
      if (a < 0 || b < 0 || e < 0 || f < 0) continue;
      const float lo = std::min({z(c, r), z(c + 1, r), z(c, r + 1), z(c + 1, r + 1)});
      const float hi = std::max({z(c, r), z(c + 1, r), z(c, r + 1), z(c + 1, r + 1)});
      if (hi - lo > o.edge_jump_m) continue;
      s.triangles.emplace_back(a, e, b);
      s.triangles.emplace_back(b, e, f);
    }
}

MeshAccuracy meshAccuracy(const Mesh& mesh, const Mesh& truth, double within_m) {
  VKL_CHECK(!mesh.triangles.empty()) << "mesh accuracy: the mesh has no triangles";
  VKL_CHECK(!truth.triangles.empty()) << "mesh accuracy: the true surface has no triangles";
  MeshAccuracy a;
  a.within_m = within_m;
  a.mesh_vertices = mesh.positions.size();
  a.true_vertices = truth.positions.size();
  {
    const SurfaceDistance to_truth(truth);
    std::vector<double> d(mesh.positions.size());
    double sum = 0;
    for (size_t i = 0; i < d.size(); ++i) sum += d[i] = to_truth(mesh.positions[i]);
    std::sort(d.begin(), d.end());
    a.mean_m = sum / double(d.size());
    a.p95_m = sortedQuantile(d, 0.95);
  }
  const SurfaceDistance to_mesh(mesh);
  size_t hit = 0;
  for (const auto& p : truth.positions) hit += to_mesh(p) <= within_m;
  a.completeness = double(hit) / double(truth.positions.size());
  return a;
}

}  // namespace vklabel::eval
