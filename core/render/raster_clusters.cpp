#include "core/render/raster_clusters.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vklabel::render::detail {

namespace {

// Octahedral bin (8 x 8) of a unit vector: neighbouring directions share a bin.
uint32_t normalBin(const Eigen::Vector3d& n) {
  const double l1 = std::abs(n.x()) + std::abs(n.y()) + std::abs(n.z());
  if (!(l1 > 0)) return 0;
  double x = n.x() / l1, y = n.y() / l1;
  if (n.z() < 0) {
    const double ox = (1 - std::abs(y)) * (x >= 0 ? 1 : -1), oy = (1 - std::abs(x)) * (y >= 0 ? 1 : -1);
    x = ox, y = oy;
  }
  const auto cell = [](double v) { return uint32_t(std::clamp(int((v + 1) * 4), 0, 7)); };
  return cell(x) * 8 + cell(y);
}

// 10 bits per axis, interleaved.
uint32_t morton(const Eigen::Vector3d& unit) {
  uint32_t m = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const uint32_t q = uint32_t(std::clamp(unit[axis], 0.0, 1.0) * 1023.0);
    for (int b = 0; b < 10; ++b) m |= ((q >> b) & 1u) << (3 * b + axis);
  }
  return m;
}

}  // namespace

PackedMesh packMesh(const Mesh& mesh) {
  PackedMesh out;
  out.lo = out.hi = mesh.positions.front().cast<double>();
  for (const auto& p : mesh.positions) out.lo = out.lo.cwiseMin(p.cast<double>()), out.hi = out.hi.cwiseMax(p.cast<double>());
  const Eigen::Vector3d extent = out.hi - out.lo, step = extent / double(kPackedMax);
  auto vertex = [&](size_t t, int k) { return mesh.positions[size_t(mesh.triangles[t][k])].cast<double>(); };
  auto normal = [&](size_t t) {
    const Eigen::Vector3d n = (vertex(t, 1) - vertex(t, 0)).cross(vertex(t, 2) - vertex(t, 0));
    const double l = n.norm();
    return l > 0 ? Eigen::Vector3d(n / l) : Eigen::Vector3d::Zero();
  };

  std::vector<std::pair<uint64_t, uint32_t>> order(mesh.triangles.size());
  for (size_t t = 0; t < order.size(); ++t) {
    const Eigen::Vector3d centroid = (vertex(t, 0) + vertex(t, 1) + vertex(t, 2)) / 3.0;
    const Eigen::Vector3d unit = (centroid - out.lo).cwiseQuotient(extent.cwiseMax(1e-12));
    order[t] = {uint64_t(normalBin(normal(t))) << 32 | morton(unit), uint32_t(t)};
  }
  std::sort(order.begin(), order.end());

  out.words.assign(order.size() * 8, 0u);
  for (size_t i = 0; i < order.size(); ++i) {
    uint32_t* words = out.words.data() + i * 8;
    for (int k = 0; k < 9; ++k) {
      const int axis = k % 3;
      const double x = vertex(order[i].second, k / 3)[axis];
      const uint64_t q =
          step[axis] > 0 ? uint64_t(std::llround(std::clamp((x - out.lo[axis]) / step[axis], 0.0, double(kPackedMax)))) : 0;
      const int bit = 21 * k, w = bit / 32, sh = bit % 32;
      words[w] |= uint32_t(q << sh);
      if (sh + 21 > 32) words[w + 1] |= uint32_t(q >> (32 - sh));
    }
  }

  for (size_t first = 0; first < order.size(); first += kClusterTriangles) {
    const size_t last = std::min(order.size(), first + kClusterTriangles);
    Cluster c;
    Eigen::Vector3d lo = vertex(order[first].second, 0), hi = lo, sum = Eigen::Vector3d::Zero();
    for (size_t i = first; i < last; ++i) {
      for (int k = 0; k < 3; ++k) lo = lo.cwiseMin(vertex(order[i].second, k)), hi = hi.cwiseMax(vertex(order[i].second, k));
      sum += normal(order[i].second);
    }
    c.centre = (lo + hi) / 2;
    for (size_t i = first; i < last; ++i)
      for (int k = 0; k < 3; ++k) c.radius = std::max(c.radius, (vertex(order[i].second, k) - c.centre).norm());
    // Packing moves a vertex by half a step per axis; and a little for rounding in the tests.
    c.radius += step.norm() + 1e-9;
    if (sum.norm() > 1e-9) {
      c.axis = sum.normalized();
      double min_cos = 1.0;
      for (size_t i = first; i < last; ++i) {
        const Eigen::Vector3d n = normal(order[i].second);
        // A degenerate triangle covers nothing; its zero normal must not widen the cone.
        if (n.squaredNorm() > 0) min_cos = std::min(min_cos, n.dot(c.axis));
      }
      c.spread = std::acos(std::clamp(min_cos, -1.0, 1.0)) + 1e-3;  // margin: packing tilts normals a hair
      c.cos_spread = std::cos(c.spread);
      c.sin_spread = std::sin(c.spread);
    }
    out.clusters.push_back(c);
  }
  return out;
}

ClusterView clusterView(const Cluster& c, const Eigen::Isometry3d& T_camera_object, const Intrinsics& K, double near_m,
                        bool back_faces_hidden) {
  const Eigen::Vector3d centre = T_camera_object * c.centre;
  if (centre.z() + c.radius < near_m) return ClusterView::Hidden;
  const ClusterView shown = centre.z() - c.radius >= near_m ? ClusterView::InFront : ClusterView::CutByNear;
  // The four side planes through the camera centre and the image's outer pixel borders (pixel u
  // spans u +- 0.5): outside when the whole sphere is beyond one of them.
  const double left = K.cx + 0.5, right = K.width - 0.5 - K.cx, top = K.cy + 0.5, bottom = K.height - 0.5 - K.cy;
  const Eigen::Vector3d planes[4] = {{K.fx, 0, left}, {-K.fx, 0, right}, {0, K.fy, top}, {0, -K.fy, bottom}};
  for (const auto& n : planes)
    if (n.dot(centre) < -c.radius * n.norm()) return ClusterView::Hidden;
  if (!back_faces_hidden || c.spread >= std::numbers::pi / 2) return shown;
  // Every triangle faces away when n . (p - eye) > 0 for all its normals n and points p: with
  // d = centre - eye, n . (p - eye) >= |d| cos(angle(axis, d) + spread) - radius.
  // The camera centre in the object frame: -R^T t.
  const Eigen::Vector3d eye = -(T_camera_object.linear().transpose() * T_camera_object.translation());
  const Eigen::Vector3d d = c.centre - eye;
  const double L = d.norm();
  if (L <= c.radius) return shown;
  const double cos_a = std::clamp(c.axis.dot(d) / L, -1.0, 1.0), sin_a = std::sqrt(1.0 - cos_a * cos_a);
  // cos(angle + spread), with angle + spread < pi / 2 (cos_a > 0 and sum of angles below 90 deg).
  const double cos_sum = cos_a * c.cos_spread - sin_a * c.sin_spread;
  const bool below_right_angle = cos_a > 0 && cos_sum > 0;
  return below_right_angle && L * cos_sum > c.radius ? ClusterView::Hidden : shown;
}

}  // namespace vklabel::render::detail
