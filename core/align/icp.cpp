#include "core/align/icp.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "core/align/detail/helpers.h"
#include "core/types/error.h"

namespace vklabel::align {

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// IRLS weight of a residual r for the kernel with parameter c.
double robustWeight(RobustKernel k, double r, double c) {
  const double a = std::abs(r);
  switch (k) {
    case RobustKernel::None:
      return 1.0;
    case RobustKernel::Huber:
      return a <= c ? 1.0 : c / a;
    case RobustKernel::Tukey: {
      if (a >= c) return 0.0;
      const double u = 1.0 - (r / c) * (r / c);
      return u * u;
    }
  }
  return 1.0;
}

struct Normal6 {
  Matrix6d H = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  double sq = 0.0;
  size_t n = 0;
};

Eigen::Matrix3d expSO3(const Eigen::Vector3d& w) {
  const double th = w.norm();
  if (th < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(th, w / th).toRotationMatrix();
}

// Gain and offset mapping model luminance to scene luminance, least squares over the matched points
// (lighting and camera response differ from the texture's); identity when they are too few or the
// matched model surface is uniform (the colour term then has no edge to use anyway).
struct Gain {
  double a = 1.0, b = 0.0;
};
Gain fitGain(const std::vector<int64_t>& match, const std::vector<uint32_t>& sel,
             const std::vector<Eigen::Vector3f>& colors, const ModelCloud& model) {
  double n = 0, sm = 0, ss = 0, smm = 0, sms = 0;
  for (size_t k = 0; k < sel.size(); ++k) {
    if (match[k] < 0) continue;
    const double m = model.luminance[size_t(match[k])], c = luminance(colors[sel[k]]);
    n += 1, sm += m, ss += c, smm += m * m, sms += m * c;
  }
  Gain g;
  if (n < 20) return g;
  const double var = smm / n - (sm / n) * (sm / n);
  if (var < 1e-4) return g;  // standard deviation below 1 %
  g.a = std::clamp((sms / n - (sm / n) * (ss / n)) / var, 0.2, 5.0);
  g.b = ss / n - g.a * sm / n;
  return g;
}

}  // namespace

IcpResult icp(const std::vector<Eigen::Vector3f>& scene_points, const ModelCloud& model,
              const Eigen::Isometry3d& T_world_object, const IcpOptions& o) {
  return icp(scene_points, {}, model, T_world_object, o);
}

IcpResult icp(const std::vector<Eigen::Vector3f>& scene_points, const std::vector<Eigen::Vector3f>& scene_colors,
              const ModelCloud& model, const Eigen::Isometry3d& T_world_object, const IcpOptions& o) {
  VKL_CHECK(scene_points.size() >= 6) << "ICP: needs at least 6 scene points, got " << scene_points.size();
  VKL_CHECK(!o.max_distances_m.empty()) << "ICP: no correspondence distances given";
  VKL_CHECK(scene_colors.empty() || scene_colors.size() == scene_points.size())
      << "ICP: " << scene_colors.size() << " colours for " << scene_points.size() << " points";
  const bool colour = o.color_weight_m > 0 && !scene_colors.empty() && !model.luminance_gradients.empty();
  IcpResult res;
  // The unknown is T_object_world: scene points move into the model frame, where the KD-tree is.
  Eigen::Isometry3d T_ow = T_world_object.inverse();
  for (size_t level = 0; level < o.max_distances_m.size(); ++level) {
    const double dmax = o.max_distances_m[level];
    VKL_CHECK(dmax > 0) << "ICP: correspondence distances must be positive";
    const double c = o.kernel_fraction * dmax;
    // The linear colour model holds within a few mm of the match: only the finest level uses it.
    const bool colour_level = colour && level + 1 == o.max_distances_m.size();
    const std::vector<uint32_t> sel = detail::randomSubset(scene_points.size(), o.max_points, o.seed + uint32_t(level));
    const int workers = detail::workerCount(o.threads, sel.size(), 1000);
    std::vector<Normal6> part(static_cast<size_t>(workers));
    std::vector<int64_t> match(sel.size());
    bool converged = false;
    for (int it = 0; it < o.max_iterations; ++it) {
      const Eigen::Isometry3f Tf = T_ow.cast<float>();
      detail::parallelChunks(sel.size(), workers, [&](size_t b, size_t e, int) {
        for (size_t k = b; k < e; ++k) match[k] = model.index.nearest(Tf * scene_points[sel[k]], float(dmax));
      });
      const Gain gain = colour_level ? fitGain(match, sel, scene_colors, model) : Gain{};
      detail::parallelChunks(sel.size(), workers, [&](size_t b, size_t e, int w) {
        Normal6 acc;
        for (size_t k = b; k < e; ++k) {
          if (match[k] < 0) continue;
          const size_t j = size_t(match[k]);
          const SurfacePoint& m = model.samples[j];
          const Eigen::Vector3d qd = (Tf * scene_points[sel[k]]).cast<double>(), nd = m.normal.cast<double>();
          const double r = nd.dot(qd - m.position.cast<double>());
          const double wgt = robustWeight(o.kernel, r, c);
          if (wgt <= 0) continue;
          Vector6d J;
          J << qd.cross(nd), nd;
          acc.H.selfadjointView<Eigen::Upper>().rankUpdate(J, wgt);
          acc.g += wgt * r * J;
          acc.sq += r * r;
          ++acc.n;
          if (!colour_level) continue;
          // Luminance of the model's colour plane at the point (the gradient lies in the tangent
          // plane, so the normal offset does not change it), against the scene's.
          const Eigen::Vector3d dL = model.luminance_gradients[j].cast<double>();
          const double rc =
              o.color_weight_m * (gain.a * (model.luminance[j] + dL.dot(qd - m.position.cast<double>())) + gain.b -
                                  luminance(scene_colors[sel[k]]));
          const double wc = robustWeight(o.kernel, rc, c);
          if (wc <= 0) continue;
          J << qd.cross(dL), dL;
          J *= o.color_weight_m * gain.a;
          acc.H.selfadjointView<Eigen::Upper>().rankUpdate(J, wc);
          acc.g += wc * rc * J;
        }
        part[size_t(w)] = acc;
      });
      Normal6 sum;
      for (const Normal6& p : part) {
        sum.H += p.H, sum.g += p.g, sum.sq += p.sq;
        sum.n += p.n;
      }
      ++res.iterations;
      res.correspondences = sum.n;
      res.rmse_m = sum.n ? std::sqrt(sum.sq / double(sum.n)) : 0.0;
      if (sum.n < 6) break;  // lost: keep the pose, report few correspondences
      Matrix6d H = sum.H.selfadjointView<Eigen::Upper>();
      // A little damping keeps directions the geometry leaves free (sliding along a plane) still.
      H.diagonal().array() += 1e-9 + 1e-6 * H.trace() / 6.0;
      const Vector6d x = -H.ldlt().solve(sum.g);
      Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
      step.linear() = expSO3(x.head<3>());
      step.translation() = x.tail<3>();
      T_ow = step * T_ow;
      if (x.head<3>().norm() < o.converged_rotation_rad && x.tail<3>().norm() < o.converged_translation_m) {
        converged = true;
        break;
      }
    }
    res.converged = converged;
  }
  res.T_world_object = T_ow.inverse();
  return res;
}

}  // namespace vklabel::align
