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

PixelBox projectedBox(const SilhouetteMesh& mesh, const Eigen::Isometry3d& T_camera_object, const Intrinsics& K,
                      int margin_px, double near_m) {
  double u_min = std::numeric_limits<double>::infinity(), v_min = u_min, u_max = -u_min, v_max = -u_min;
  for (const Eigen::Vector3f& p_object : mesh.positions) {
    const Eigen::Vector3d p = T_camera_object * p_object.cast<double>();
    if (p.z() < near_m) return {};
    const double u = K.fx * p.x() / p.z() + K.cx, v = K.fy * p.y() / p.z() + K.cy;
    u_min = std::min(u_min, u), u_max = std::max(u_max, u), v_min = std::min(v_min, v), v_max = std::max(v_max, v);
  }
  if (mesh.positions.empty()) return {};
  const int u0 = std::max(0, int(std::floor(u_min)) - margin_px), v0 = std::max(0, int(std::floor(v_min)) - margin_px);
  const int u1 = std::min(K.width - 1, int(std::ceil(u_max)) + margin_px);
  const int v1 = std::min(K.height - 1, int(std::ceil(v_max)) + margin_px);
  if (u1 < u0 || v1 < v0) return {};
  return {u0, v0, u1 - u0 + 1, v1 - v0 + 1};
}

void rasterSilhouette(const SilhouetteMesh& mesh, const Eigen::Isometry3f& T_camera_object, const Intrinsics& K,
                      const PixelBox& box, std::vector<uint32_t>& stamp, uint32_t pass,
                      std::vector<uint32_t>& covered, float near_m) {
  covered.clear();
  if (box.width <= 0 || box.height <= 0) return;
  stamp.resize(box.pixels(), 0u);
  const float fx = float(K.fx), fy = float(K.fy), cx = float(K.cx) - float(box.u0), cy = float(K.cy) - float(box.v0);
  std::vector<Eigen::Vector2f> projected(mesh.positions.size());
  std::vector<bool> in_front(mesh.positions.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const Eigen::Vector3f p = T_camera_object * mesh.positions[i];
    in_front[i] = p.z() >= near_m;
    projected[i] = {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};  // window coordinates
  }
  const int w = box.width, h = box.height;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if (!in_front[size_t(t[0])] || !in_front[size_t(t[1])] || !in_front[size_t(t[2])]) continue;
    Eigen::Vector2f a = projected[size_t(t[0])], b = projected[size_t(t[1])], c = projected[size_t(t[2])];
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
      uint32_t* row = stamp.data() + size_t(y) * size_t(w);
      for (int x = x0; x <= x1; ++x, e0 += dx0, e1 += dx1, e2 += dx2) {
        if (e0 < 0.0f || e1 < 0.0f || e2 < 0.0f || row[x] == pass) continue;
        row[x] = pass;
        covered.push_back(uint32_t(y * w + x));
      }
    }
  }
}

}  // namespace vklabel::align
