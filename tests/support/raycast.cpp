#include "tests/support/raycast.h"

#include <cmath>
#include <limits>

namespace vklabel::test {

namespace {
// Möller–Trumbore; returns ray parameter t (ray dir has z = 1, so t = camera depth) or +inf.
float intersect(const Eigen::Vector3f& d, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                const Eigen::Vector3f& c) {
  const Eigen::Vector3f e1 = b - a, e2 = c - a;
  const Eigen::Vector3f p = d.cross(e2);
  const float det = e1.dot(p);
  if (std::abs(det) < 1e-12f) return std::numeric_limits<float>::infinity();
  const float inv = 1.0f / det;
  const Eigen::Vector3f s = -a;  // ray origin at the camera centre
  const float u = s.dot(p) * inv;
  if (u < 0.0f || u > 1.0f) return std::numeric_limits<float>::infinity();
  const Eigen::Vector3f q = s.cross(e1);
  const float v = d.dot(q) * inv;
  if (v < 0.0f || u + v > 1.0f) return std::numeric_limits<float>::infinity();
  const float t = e2.dot(q) * inv;
  return t > 0.0f ? t : std::numeric_limits<float>::infinity();
}
}  // namespace

RaycastResult raycast(const Intrinsics& K, const std::vector<RaycastObject>& objects, int margin_x, int margin_y) {
  const int w = K.width + 2 * margin_x, h = K.height + 2 * margin_y;
  RaycastResult r;
  r.ids = ImageU16(w, h, 0);
  r.depth = ImageF32(w, h, 0.0f);
  for (size_t k = 0; k < objects.size(); ++k) {
    const auto& o = objects[k];
    std::vector<Eigen::Vector3f> cam(o.mesh->positions.size());
    for (size_t i = 0; i < cam.size(); ++i) cam[i] = (o.T_camera_object * o.mesh->positions[i].cast<double>()).cast<float>();
    ImageF32 od(w, h, 0.0f);
    // Per-triangle bounding boxes in pixels keep this fast enough for test sizes.
    for (const auto& t : o.mesh->triangles) {
      const Eigen::Vector3f &a = cam[t[0]], &b = cam[t[1]], &c = cam[t[2]];
      if (a.z() <= 1e-3f || b.z() <= 1e-3f || c.z() <= 1e-3f) continue;
      float umin = 1e30f, umax = -1e30f, vmin = 1e30f, vmax = -1e30f;
      for (const auto* p : {&a, &b, &c}) {
        const float u = float(K.fx) * p->x() / p->z() + float(K.cx) + margin_x;
        const float v = float(K.fy) * p->y() / p->z() + float(K.cy) + margin_y;
        umin = std::min(umin, u), umax = std::max(umax, u), vmin = std::min(vmin, v), vmax = std::max(vmax, v);
      }
      for (int v = std::max(0, int(std::floor(vmin))); v <= std::min(h - 1, int(std::ceil(vmax))); ++v)
        for (int u = std::max(0, int(std::floor(umin))); u <= std::min(w - 1, int(std::ceil(umax))); ++u) {
          const Eigen::Vector3f d(float((u - margin_x - K.cx) / K.fx), float((v - margin_y - K.cy) / K.fy), 1.0f);
          const float z = intersect(d, a, b, c);
          if (std::isfinite(z) && (od.at(u, v) == 0.0f || z < od.at(u, v))) od.at(u, v) = z;
        }
    }
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const float z = od.at(u, v);
        if (z > 0.0f && (r.depth.at(u, v) == 0.0f || z < r.depth.at(u, v))) {
          r.depth.at(u, v) = z;
          r.ids.at(u, v) = o.id;
        }
      }
    r.object_depth.push_back(std::move(od));
  }
  return r;
}

}  // namespace vklabel::test
