#pragma once
// Exact depth images of analytic shapes (a sphere, an axis-aligned box) seen from cameras round
// them, for the TSDF tests: ray casting in closed form, no mesh in between.
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <vector>

#include "core/types/frame.h"
#include "core/types/intrinsics.h"

namespace vklabel::test {

struct AnalyticScene {
  bool sphere = true;
  bool inside = false;                                      // the cameras inside the sphere, as at a room's walls
  double radius_m = 0.15;                                   // sphere, centred at the origin
  Eigen::Vector3d half_m = Eigen::Vector3d(0.1, 0.075, 0.05);  // box, centred at the origin
  // Distance along the unit ray from o (world), +inf when missed.
  double hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    const double inf = std::numeric_limits<double>::infinity();
    if (sphere) {
      const double b = o.dot(d), c = o.squaredNorm() - radius_m * radius_m, disc = b * b - c;
      if (disc < 0) return inf;
      const double t = inside ? -b + std::sqrt(disc) : -b - std::sqrt(disc);
      return t > 0 ? t : inf;
    }
    double t0 = -inf, t1 = inf;
    for (int i = 0; i < 3; ++i) {
      const double a = (-half_m[i] - o[i]) / d[i], b = (half_m[i] - o[i]) / d[i];
      t0 = std::max(t0, std::min(a, b)), t1 = std::min(t1, std::max(a, b));
    }
    return t0 <= t1 && t0 > 0 ? t0 : inf;
  }
  // Distance of p to the true surface.
  double distance(const Eigen::Vector3d& p) const {
    if (sphere) return std::abs(p.norm() - radius_m);
    const Eigen::Vector3d q = p.cwiseAbs() - half_m;
    const double outside = q.cwiseMax(0.0).norm(), inside = std::min(q.maxCoeff(), 0.0);
    return std::abs(outside + inside);
  }
};

// A camera at `eye` looking at `target` (z forward, y down, OpenCV), as T_world_camera.
inline Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d up = std::abs(z.z()) > 0.99 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d x = z.cross(-up).normalized(), y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << x, y, z;
  T.translation() = eye;
  return T;
}
inline Eigen::Isometry3d lookAtOrigin(const Eigen::Vector3d& eye) { return lookAt(eye, Eigen::Vector3d::Zero()); }

// Views from `rings` elevations and `per_ring` azimuths at `distance` m, plus straight above and
// below. The azimuths start off the axes, so that no grid plane holds a camera's optical axis
// (where projections land on pixel borders and CPU and GPU rounding may part).
inline std::vector<Eigen::Isometry3d> viewsAround(double distance, int rings, int per_ring) {
  std::vector<Eigen::Isometry3d> v;
  for (int r = 0; r < rings; ++r) {
    const double el = -1.0 + 2.0 * (r + 0.5) / rings;  // radians, about +-57 degrees
    for (int a = 0; a < per_ring; ++a) {
      const double az = 0.37 + 2 * M_PI * (a + 0.5 * r) / per_ring;
      v.push_back(lookAtOrigin(distance * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                                          std::sin(el))));
    }
  }
  v.push_back(lookAtOrigin({0.013, 0.007, distance}));
  v.push_back(lookAtOrigin({0.011, -0.009, -distance}));
  return v;
}

// Depth (camera z, metres) and a colour that varies with the surface point.
inline Frame renderView(const AnalyticScene& s, const Intrinsics& K, const Eigen::Isometry3d& T_world_camera, int index) {
  Frame f;
  f.index = index;
  f.intrinsics = K;
  f.depth = ImageF32(K.width, K.height);
  f.color = ImageRgb8(K.width, K.height);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d ray((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      const Eigen::Vector3d d = T_world_camera.linear() * ray.normalized();
      const double t = s.hit(T_world_camera.translation(), d);
      if (!std::isfinite(t)) continue;
      f.depth.at(u, v) = float(t / ray.norm());
      const Eigen::Vector3d p = T_world_camera.translation() + t * d;
      for (int c = 0; c < 3; ++c) f.color.at(u, v, c) = uint8_t(128 + 100 * std::sin(20 * p[c]));
    }
  return f;
}

}  // namespace vklabel::test
