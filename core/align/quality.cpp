#include "core/align/quality.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "core/align/detail/helpers.h"
#include "core/align/point_index.h"

namespace vklabel::align {

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();

// Pixel of a view-frame point; false outside the image (cheaper than lround, which showed in profiles).
inline bool toPixel(float focal, float centre, int size, const Eigen::Vector3f& q, int& u, int& w) {
  const float x = focal * q.x() / q.z() + centre + 0.5f, y = focal * q.y() / q.z() + centre + 0.5f;
  if (!(x >= 0.0f && y >= 0.0f && x < float(size) && y < float(size))) return false;
  u = int(x), w = int(y);
  return true;
}
}  // namespace

SceneVisibility::SceneVisibility(const AlignTarget& target, const Eigen::Vector3d& centre, double radius,
                                 const VisibilityOptions& o, double table_clearance_m)
    : pixel_m_(o.pixel_m),
      occlusion_margin_m_(o.occlusion_margin_m),
      T_world_table_(target.T_world_table),
      table_clearance_m_(table_clearance_m) {
  const size_t n = target.viewpoints.size(),
               step = std::max<size_t>(1, (n + o.max_views - 1) / std::max<size_t>(1, o.max_views));
  for (size_t k = 0; k < n; k += step) {
    const Eigen::Vector3d eye = target.viewpoints[k];
    const double dist = (centre - eye).norm();
    if (dist < 1.2 * radius) continue;  // a camera inside the sphere cannot frame it
    const Eigen::Vector3d z = (centre - eye) / dist;
    Eigen::Vector3d x = z.unitOrthogonal();
    const Eigen::Vector3d y = z.cross(x);
    Eigen::Matrix3d R;
    R.row(0) = x.transpose(), R.row(1) = y.transpose(), R.row(2) = z.transpose();
    View v;
    v.T_view_world.linear() = R.cast<float>();
    v.T_view_world.translation() = (-R * eye).cast<float>();
    v.focal = float(dist / o.pixel_m);
    const double half = v.focal * radius / std::sqrt(dist * dist - radius * radius);
    v.size = 2 * int(std::ceil(half)) + 3;
    v.centre = float(v.size / 2);
    v.depth.assign(size_t(v.size) * size_t(v.size), kInf);
    // Scene splats of 3x3 pixels: scene points are often sparser than the virtual pixels.
    for (const Eigen::Vector3f& p : target.all_points) {
      const Eigen::Vector3f q = v.T_view_world * p;
      int u, w;
      if (q.z() <= 1e-3f || !toPixel(v.focal, v.centre, v.size, q, u, w)) continue;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, ww = w + dv;
          if (uu < 0 || ww < 0 || uu >= v.size || ww >= v.size) continue;
          float& d = v.depth[size_t(ww) * size_t(v.size) + size_t(uu)];
          d = std::min(d, q.z());
        }
    }
    views_.push_back(std::move(v));
  }
  no_viewpoints_ = views_.empty();  // no camera (or none outside the sphere) to reason with
}

std::vector<uint32_t> SceneVisibility::expectedSamples(const ModelCloud& model, const Eigen::Isometry3d& T_world_object,
                                                       size_t stride) const {
  stride = std::max<size_t>(1, stride);
  const Eigen::Isometry3f T = T_world_object.cast<float>();
  Eigen::RowVector4f up = Eigen::RowVector4f::Zero();
  if (T_world_table_) up = (T_world_table_->inverse() * T_world_object).matrix().row(2).cast<float>();
  const auto above = [&](const Eigen::Vector3f& p_obj) {
    return !T_world_table_ || up.head<3>().dot(p_obj) + up[3] >= float(table_clearance_m_);
  };
  std::vector<uint32_t> out;
  if (no_viewpoints_) {
    for (size_t i = 0; i < model.samples.size(); i += stride)
      if (above(model.samples[i].position)) out.push_back(uint32_t(i));
    return out;
  }
  // Splat size that closes the gaps between the considered samples.
  const double spacing = model.spacing * std::sqrt(double(stride));
  const int k = std::max(0, int(std::ceil(spacing / pixel_m_)) - 1);
  const float self_tol = float(2.0 * pixel_m_ + 0.002), margin = float(occlusion_margin_m_);
  std::vector<uint8_t> expected(model.samples.size(), 0);
  std::vector<float> zbuf;
  for (const View& v : views_) {
    zbuf.assign(v.depth.size(), kInf);
    const Eigen::Isometry3f T_vo = v.T_view_world * T;
    const auto pixel = [&](const Eigen::Vector3f& q, int& u, int& w) {
      return toPixel(v.focal, v.centre, v.size, q, u, w);
    };
    for (size_t i = 0; i < model.samples.size(); i += stride) {
      const Eigen::Vector3f q = T_vo * model.samples[i].position;
      int u, w;
      if (q.z() <= 1e-3f || !pixel(q, u, w)) continue;
      for (int dv = -k; dv <= k; ++dv)
        for (int du = -k; du <= k; ++du) {
          const int uu = u + du, ww = w + dv;
          if (uu < 0 || ww < 0 || uu >= v.size || ww >= v.size) continue;
          float& d = zbuf[size_t(ww) * size_t(v.size) + size_t(uu)];
          d = std::min(d, q.z());
        }
    }
    const Eigen::Matrix3f R_vo = T_vo.linear();
    for (size_t i = 0; i < model.samples.size(); i += stride) {
      if (expected[i]) continue;
      const Eigen::Vector3f q = T_vo * model.samples[i].position;
      int u, w;
      if (q.z() <= 1e-3f || !pixel(q, u, w)) continue;
      // Facing: the normal against the ray from the eye (the view origin) to the point.
      const Eigen::Vector3f n = R_vo * model.samples[i].normal;
      if (-n.dot(q) <= 0.1f * q.norm()) continue;
      const size_t px = size_t(w) * size_t(v.size) + size_t(u);
      if (q.z() > zbuf[px] + self_tol) continue;                            // behind the model's own surface
      if (!(v.depth[px] < kInf) || v.depth[px] < q.z() - margin) continue;  // no data, or hidden by the scene
      if (!above(model.samples[i].position)) continue;
      expected[i] = 1;
    }
  }
  for (size_t i = 0; i < expected.size(); ++i)
    if (expected[i]) out.push_back(uint32_t(i));
  return out;
}

Residuals residuals(const std::vector<Eigen::Vector3f>& scene_points, const ModelCloud& model,
                    const Eigen::Isometry3d& T_world_object, double inlier_distance_m, int threads) {
  Residuals r;
  r.points = scene_points.size();
  const Eigen::Isometry3f T_ow = T_world_object.inverse().cast<float>();
  const float dmax = float(inlier_distance_m);
  const int workers = detail::workerCount(threads, scene_points.size(), 4000);
  std::vector<std::pair<size_t, double>> part(static_cast<size_t>(workers), {0, 0.0});
  detail::parallelChunks(scene_points.size(), workers, [&](size_t b, size_t e, int w) {
    size_t n = 0;
    double sq = 0.0;
    for (size_t i = b; i < e; ++i) {
      const Eigen::Vector3f q = T_ow * scene_points[i];
      const int64_t j = model.index.nearest(q, dmax);
      if (j < 0) continue;
      const SurfacePoint& m = model.samples[size_t(j)];
      const double d = m.normal.dot(q - m.position);
      sq += d * d;
      ++n;
    }
    part[size_t(w)] = {n, sq};
  });
  double sq = 0.0;
  for (const auto& [n, s] : part) r.inliers += n, sq += s;
  r.rmse_m = r.inliers ? std::sqrt(sq / double(r.inliers)) : 0.0;
  return r;
}

std::optional<double> colorAgreement(const std::vector<Eigen::Vector3f>& points,
                                     const std::vector<Eigen::Vector3f>& colors, const ModelCloud& model,
                                     const Eigen::Isometry3d& T_world_object, double distance_m) {
  if (colors.size() != points.size() || model.colors.empty()) return std::nullopt;
  const Eigen::Isometry3f T_ow = T_world_object.inverse().cast<float>();
  // Per channel sums: the correlation is over the three channels pooled, each centred on its own
  // mean, so hue differences count as well as brightness.
  double n = 0;
  Eigen::Vector3d sa = Eigen::Vector3d::Zero(), sb = sa, saa = sa, sbb = sa, sab = sa;
  for (size_t i = 0; i < points.size(); ++i) {
    const int64_t j = model.index.nearest(T_ow * points[i], float(distance_m));
    if (j < 0) continue;
    const Eigen::Vector3d a = colors[i].cast<double>(), b = model.colors[size_t(j)].cast<double>();
    n += 1, sa += a, sb += b, saa += a.cwiseProduct(a), sbb += b.cwiseProduct(b), sab += a.cwiseProduct(b);
  }
  if (n < 50) return std::nullopt;
  const double va = (saa / n - (sa / n).cwiseProduct(sa / n)).sum(),
               vb = (sbb / n - (sb / n).cwiseProduct(sb / n)).sum();
  constexpr double kUniform = 3 * 0.03 * 0.03;  // colour standard deviation below 3 %: no pattern to compare
  if (vb < kUniform || va <= 0) return std::nullopt;
  return (sab / n - (sa / n).cwiseProduct(sb / n)).sum() / std::sqrt(va * vb);
}

FitQuality evaluateFit(const std::vector<Eigen::Vector3f>& points, const ModelCloud& model,
                       const Eigen::Isometry3d& T_world_object, const AlignTarget& target, const QualityOptions& o) {
  const SceneVisibility vis(target, T_world_object * model.centroid, model.radius, o.visibility, o.table_clearance_m);
  return evaluateFit(points, model, T_world_object, vis, o);
}

FitQuality evaluateFit(const std::vector<Eigen::Vector3f>& points, const ModelCloud& model,
                       const Eigen::Isometry3d& T_world_object, const SceneVisibility& vis, const QualityOptions& o) {
  FitQuality q;
  const Residuals r = residuals(points, model, T_world_object, o.inlier_distance_m, o.threads);
  q.points = r.points;
  q.inliers = r.inliers;
  q.rmse_m = r.rmse_m;
  q.inlier_fraction = r.points ? double(r.inliers) / double(r.points) : 0.0;
  const size_t stride = std::max<size_t>(1, model.samples.size() / std::max<size_t>(1, o.max_model_samples));
  const std::vector<uint32_t> expected = vis.expectedSamples(model, T_world_object, stride);
  if (!expected.empty() && !points.empty()) {
    const PointIndex index(points);
    const Eigen::Isometry3f T = T_world_object.cast<float>();
    size_t covered = 0;
    for (uint32_t i : expected)
      covered += index.nearest(T * model.samples[i].position, float(o.inlier_distance_m)) >= 0;
    q.overlap = double(covered) / double(expected.size());
  }
  q.passed = q.points > 0 && q.rmse_m <= o.max_rmse_m && q.inlier_fraction >= o.min_inlier_fraction &&
             q.overlap >= o.min_overlap;
  return q;
}

std::string qualityProblems(const FitQuality& q, const QualityOptions& o) {
  std::ostringstream why;
  why.setf(std::ios::fixed);
  why.precision(1);
  const auto item = [&]() -> std::ostringstream& { return why.tellp() > 0 ? (why << "; ", why) : why; };
  if (q.points == 0) item() << "no scene points near the pose";
  if (q.rmse_m > o.max_rmse_m) item() << "RMSE " << q.rmse_m * 1000 << " mm > " << o.max_rmse_m * 1000 << " mm";
  if (q.inlier_fraction < o.min_inlier_fraction)
    item() << "inliers " << 100 * q.inlier_fraction << " % < " << 100 * o.min_inlier_fraction << " %";
  if (q.overlap < o.min_overlap) item() << "overlap " << 100 * q.overlap << " % < " << 100 * o.min_overlap << " %";
  return why.str();
}

}  // namespace vklabel::align
