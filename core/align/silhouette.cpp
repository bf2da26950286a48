#include "core/align/silhouette.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/mesh/geometry.h"
#include "core/mesh/simplify.h"

namespace vklabel::align {

SilhouetteMesh makeSilhouetteMesh(const Mesh& mesh, size_t max_triangles, double max_error_m) {
  const Mesh simplified =
      mesh::simplify(mesh::weldPositions(mesh), {.target_triangles = max_triangles, .max_error_m = max_error_m}).mesh;
  return {simplified.positions, simplified.triangles};
}

std::optional<ProjectedBounds> projectedBounds(const SilhouetteMesh& mesh, const Eigen::Isometry3d& T_camera_object,
                                               const Intrinsics& K, double near_m) {
  if (mesh.positions.empty()) return std::nullopt;
  ProjectedBounds b{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                    -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (const Eigen::Vector3f& p_object : mesh.positions) {
    const Eigen::Vector3d p = T_camera_object * p_object.cast<double>();
    if (p.z() < near_m) return std::nullopt;
    const double u = K.fx * p.x() / p.z() + K.cx, v = K.fy * p.y() / p.z() + K.cy;
    b.u0 = std::min(b.u0, u), b.u1 = std::max(b.u1, u), b.v0 = std::min(b.v0, v), b.v1 = std::max(b.v1, v);
  }
  return b;
}

double ProjectedBounds::shareInImage(const Intrinsics& K) const {
  const double area = (u1 - u0) * (v1 - v0);
  if (!(area > 0)) return 0.0;
  const double w = std::min(u1, K.width - 0.5) - std::max(u0, -0.5), h = std::min(v1, K.height - 0.5) - std::max(v0, -0.5);
  return w > 0 && h > 0 ? w * h / area : 0.0;
}

PixelBox projectedBox(const SilhouetteMesh& mesh, const Eigen::Isometry3d& T_camera_object, const Intrinsics& K,
                      int margin_px, double near_m) {
  const std::optional<ProjectedBounds> b = projectedBounds(mesh, T_camera_object, K, near_m);
  if (!b) return {};
  const int u0 = std::max(0, int(std::floor(b->u0)) - margin_px), v0 = std::max(0, int(std::floor(b->v0)) - margin_px);
  const int u1 = std::min(K.width - 1, int(std::ceil(b->u1)) + margin_px);
  const int v1 = std::min(K.height - 1, int(std::ceil(b->v1)) + margin_px);
  if (u1 < u0 || v1 < v0) return {};
  return {u0, v0, u1 - u0 + 1, v1 - v0 + 1};
}

const std::vector<uint32_t>& rasterSilhouette(const SilhouetteMesh& mesh, const Eigen::Isometry3f& T_camera_object,
                                              const Intrinsics& K, const PixelBox& box, SilhouetteBuffers& buffers,
                                              float near_m) {
  std::vector<uint32_t>& covered = buffers.covered;
  covered.clear();
  if (box.width <= 0 || box.height <= 0) return covered;
  buffers.stamp.resize(box.pixels(), 0u);
  const uint32_t pass = ++buffers.pass;
  const float fx = float(K.fx), fy = float(K.fy), cx = float(K.cx) - float(box.u0), cy = float(K.cy) - float(box.v0);
  std::vector<Eigen::Vector3f>& projected = buffers.projected;
  projected.resize(mesh.positions.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const Eigen::Vector3f p = T_camera_object * mesh.positions[i];
    projected[i] = {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy, p.z()};  // window coordinates, depth
  }
  const int w = box.width, h = box.height;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3f &pa = projected[size_t(t[0])], &pb = projected[size_t(t[1])], &pc = projected[size_t(t[2])];
    if (pa.z() < near_m || pb.z() < near_m || pc.z() < near_m) continue;
    Eigen::Vector2f a = pa.head<2>(), b = pb.head<2>(), c = pc.head<2>();
    float area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (area == 0.0f) continue;
    if (area < 0.0f) std::swap(b, c), area = -area;  // both windings: a silhouette has no back faces
    const int x0 = std::max(0, int(std::ceil(std::min({a.x(), b.x(), c.x()}))));
    const int x1 = std::min(w - 1, int(std::floor(std::max({a.x(), b.x(), c.x()}))));
    const int y0 = std::max(0, int(std::ceil(std::min({a.y(), b.y(), c.y()}))));
    const int y1 = std::min(h - 1, int(std::floor(std::max({a.y(), b.y(), c.y()}))));
    if (x0 > x1 || y0 > y1) continue;
    // Edge functions, >= 0 inside; stepped along the row.
    auto edge = [](const Eigen::Vector2f& p, const Eigen::Vector2f& q, float x, float y) {
      return (q.x() - p.x()) * (y - p.y()) - (q.y() - p.y()) * (x - p.x());
    };
    const float dx0 = -(c.y() - b.y()), dx1 = -(a.y() - c.y()), dx2 = -(b.y() - a.y());
    for (int y = y0; y <= y1; ++y) {
      float e0 = edge(b, c, float(x0), float(y)), e1 = edge(c, a, float(x0), float(y)), e2 = edge(a, b, float(x0), float(y));
      uint32_t* row = buffers.stamp.data() + size_t(y) * size_t(w);
      for (int x = x0; x <= x1; ++x, e0 += dx0, e1 += dx1, e2 += dx2) {
        if (e0 < 0.0f || e1 < 0.0f || e2 < 0.0f || row[x] == pass) continue;
        row[x] = pass;
        covered.push_back(uint32_t(y * w + x));
      }
    }
  }
  return covered;
}

}  // namespace vklabel::align
