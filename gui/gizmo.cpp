#include "gui/gizmo.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vklabel::gui {

namespace {

constexpr int kRingSegments = 48;
constexpr double kArrowStart = 0.2, kHeadStart = 0.8;  // fractions of the arrow length

// The handle's shape in world coordinates, two points per segment: the arrow's shaft and head, or
// the ring.
std::vector<Eigen::Vector3d> handleSegments(const Gizmo& g, const GizmoHandle& h) {
  const Eigen::Vector3d a = g.axes.col(h.axis);
  if (h.kind == GizmoHandle::Move)
    return {g.centre + kArrowStart * g.arrow_m * a, g.centre + kHeadStart * g.arrow_m * a,
            g.centre + kHeadStart * g.arrow_m * a, g.centre + g.arrow_m * a};
  const Eigen::Vector3d u = g.axes.col((h.axis + 1) % 3), v = g.axes.col((h.axis + 2) % 3);
  std::vector<Eigen::Vector3d> s;
  for (int k = 0; k < kRingSegments; ++k)
    for (int e : {k, k + 1}) {
      const double t = 2 * M_PI * e / kRingSegments;
      s.push_back(g.centre + g.ring_m * (std::cos(t) * u + std::sin(t) * v));
    }
  return s;
}

double pixelToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double t = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

// The ray through view pixel `px`: origin and unit direction, world.
std::pair<Eigen::Vector3d, Eigen::Vector3d> pixelRay(const ViewCamera& c, const Eigen::Vector2d& px) {
  const Eigen::Vector3d d((px.x() - c.K.cx) / c.K.fx, (px.y() - c.K.cy) / c.K.fy, 1.0);
  return {c.T_world_camera.translation(), (c.T_world_camera.linear() * d).normalized()};
}

}  // namespace

Gizmo makeGizmo(const Eigen::Vector3d& centre, const Eigen::Matrix3d& axes, const ViewCamera& camera) {
  Gizmo g;
  g.centre = centre;
  g.axes = axes;
  const double z = std::max((camera.T_world_camera.inverse() * centre).z(), camera.near_m);
  g.arrow_m = kGizmoArrowPx * z / camera.K.fy;
  g.ring_m = kGizmoRingPx * z / camera.K.fy;
  return g;
}

std::optional<GizmoHandle> hitGizmo(const Gizmo& gizmo, const ViewCamera& camera, const Eigen::Vector2d& px) {
  std::optional<GizmoHandle> best;
  double best_px = kGizmoGrabPx;
  for (GizmoHandle::Kind kind : {GizmoHandle::Move, GizmoHandle::Turn})
    for (int axis = 0; axis < 3; ++axis) {
      const GizmoHandle h{kind, axis};
      const std::vector<Eigen::Vector3d> s = handleSegments(gizmo, h);
      for (size_t i = 0; i + 1 < s.size(); i += 2) {
        Eigen::Vector2d a, b;
        if (!camera.project(s[i], &a) || !camera.project(s[i + 1], &b)) continue;
        const double d = pixelToSegment(px, a, b);
        if (d <= best_px) best_px = d, best = h;
      }
    }
  return best;
}

Eigen::Isometry3d dragGizmo(const Gizmo& g, const ViewCamera& camera, const GizmoHandle& h, const Eigen::Vector2d& from,
                            const Eigen::Vector2d& to) {
  const Eigen::Vector3d a = g.axes.col(h.axis);
  const auto [o0, d0] = pixelRay(camera, from);
  const auto [o1, d1] = pixelRay(camera, to);
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  if (h.kind == GizmoHandle::Move) {
    // The axis point c + t a nearest the ray o + s d (both directions unit).
    const auto along = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& d) -> std::optional<double> {
      const double b = a.dot(d), denom = 1.0 - b * b;
      if (denom < 1e-4) return std::nullopt;  // the axis points along the ray
      const Eigen::Vector3d w = g.centre - o;
      return (b * d.dot(w) - a.dot(w)) / denom;
    };
    const auto t0 = along(o0, d0), t1 = along(o1, d1);
    if (t0 && t1) M.translation() = (*t1 - *t0) * a;
    return M;
  }
  // Where a ray meets the ring's plane, unless it runs nearly along the plane.
  const auto onPlane = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& d) -> std::optional<Eigen::Vector3d> {
    if (std::abs(a.dot(d)) < 0.1) return std::nullopt;
    const double s = a.dot(g.centre - o) / a.dot(d);
    if (s <= 0) return std::nullopt;
    return o + s * d - g.centre;
  };
  double angle = 0;
  const auto v0 = onPlane(o0, d0), v1 = onPlane(o1, d1);
  if (v0 && v1) {
    angle = std::atan2(a.dot(v0->cross(*v1)), v0->dot(*v1));
  } else {
    // Seen nearly edge-on, the ring is about a line on screen, and a pixel on it may show two ring
    // points: the ring angles drawn nearest each pixel (local minima of the pixel distance within
    // a pixel of the nearest, 0.1 degree steps); under the press the one nearer the camera, under
    // the cursor the one nearest in angle to it.
    const Eigen::Vector3d u = g.axes.col((h.axis + 1) % 3), v = g.axes.col((h.axis + 2) % 3);
    const Eigen::Isometry3d T_camera_world = camera.T_world_camera.inverse();
    constexpr int kSteps = 3600;
    const auto angleOf = [](int k) { return 2 * M_PI * k / kSteps; };
    const auto candidates = [&](const Eigen::Vector2d& px) {
      std::vector<double> d(kSteps);
      for (int k = 0; k < kSteps; ++k) {
        Eigen::Vector2d q;
        const Eigen::Vector3d w = g.centre + g.ring_m * (std::cos(angleOf(k)) * u + std::sin(angleOf(k)) * v);
        d[k] = camera.project(w, &q) ? (q - px).norm() : std::numeric_limits<double>::infinity();
      }
      const double nearest = *std::min_element(d.begin(), d.end());
      std::vector<int> out;
      for (int k = 0; k < kSteps; ++k)
        if (d[k] < nearest + 1.0 && d[k] <= d[(k + kSteps - 1) % kSteps] && d[k] <= d[(k + 1) % kSteps])
          out.push_back(k);
      return out;
    };
    const auto depth = [&](int k) {
      return (T_camera_world * (g.centre + g.ring_m * (std::cos(angleOf(k)) * u + std::sin(angleOf(k)) * v))).z();
    };
    const auto wrap = [](double t) { return std::remainder(t, 2 * M_PI); };
    const std::vector<int> at_press = candidates(from), at_cursor = candidates(to);
    if (at_press.empty() || at_cursor.empty()) return M;
    const int k0 =
        *std::min_element(at_press.begin(), at_press.end(), [&](int i, int j) { return depth(i) < depth(j); });
    const int k1 = *std::min_element(at_cursor.begin(), at_cursor.end(), [&](int i, int j) {
      return std::abs(wrap(angleOf(i) - angleOf(k0))) < std::abs(wrap(angleOf(j) - angleOf(k0)));
    });
    angle = wrap(angleOf(k1) - angleOf(k0));
  }
  M.linear() = Eigen::AngleAxisd(angle, a).toRotationMatrix();
  M.translation() = g.centre - M.linear() * g.centre;
  return M;
}

std::vector<Lines> gizmoLines(const Gizmo& gizmo, const std::optional<GizmoHandle>& active) {
  const Eigen::Vector3f kColors[3] = {{0.95f, 0.25f, 0.2f}, {0.25f, 0.85f, 0.3f}, {0.3f, 0.5f, 1.0f}};
  std::vector<Lines> out;
  for (GizmoHandle::Kind kind : {GizmoHandle::Turn, GizmoHandle::Move})
    for (int axis = 0; axis < 3; ++axis) {
      const GizmoHandle h{kind, axis};
      const Eigen::Vector3f rgb = active == h ? Eigen::Vector3f(1.0f, 0.9f, 0.1f) : kColors[axis];
      std::vector<Eigen::Vector3d> s = handleSegments(gizmo, h);
      if (kind == GizmoHandle::Turn) {
        out.push_back({std::move(s), rgb, 2.5f});
      } else {  // shaft, then a wider head
        out.push_back({{s[0], s[1]}, rgb, 3.0f});
        out.push_back({{s[2], s[3]}, rgb, 10.0f});
      }
    }
  return out;
}

}  // namespace vklabel::gui
