#include "core/fusion/reference/tracking_reference.h"

#include <algorithm>
#include <cmath>

#include "core/fusion/track.h"

namespace vklabel::fusion {

namespace {

double huber(double e, double k) { return e <= k ? 1.0 : k / e; }

void accumulate(kernels::NormalEquations& ne, const Eigen::Matrix<double, 6, 1>& J, double r, double w,
                bool secondary) {
  ne.JtJ += w * J * J.transpose();
  ne.Jtr += w * J * r;
  if (secondary) {
    ne.secondary_residual_sq += w * r * r;
    ++ne.secondary_count;
  } else {
    ne.weighted_residual_sq += w * r * r;
    ++ne.count;
  }
}

}  // namespace

kernels::NormalEquations trackingSystemReference(const TrackingMaps& m, const Eigen::Isometry3d& T,
                                                 const Eigen::Isometry3d& T_model_world, const FusionConfig& c,
                                                 float rgb_weight) {
  kernels::NormalEquations ne;
  const Intrinsics& K = m.K;
  const int W = K.width, H = K.height;
  const double cos_angle = std::cos(c.icp_angle_threshold_deg * 3.14159265358979323846 / 180.0);
  const double sa = c.icp_sigma_a, sb = c.icp_sigma_b;
  const bool checker = onCheckerboard(c, m.level, W, H);
  const double row_weight = checker ? 2.0 : 1.0;
  for (int pix = 0; pix < W * H; ++pix) {
    if (checker && (pix % W + pix / W) % 2 != 0) continue;
    // ICP term of the current pixel.
    const Eigen::Vector4f& v = m.cur_vertex[size_t(pix)];
    const Eigen::Vector4f& n = m.cur_normal[size_t(pix)];
    if (v.w() > 0 && n.w() > 0) {
      const Eigen::Vector3d vw = T * v.head<3>().cast<double>();
      const Eigen::Vector3d nw = T.linear() * n.head<3>().cast<double>();
      const Eigen::Vector3d pm = T_model_world * vw;
      if (pm.z() > 0) {
        const long u = std::lround(K.fx * pm.x() / pm.z() + K.cx), vv = std::lround(K.fy * pm.y() / pm.z() + K.cy);
        if (u >= 0 && vv >= 0 && u < W && vv < H) {
          const size_t mi = size_t(vv * W + u);
          const Eigen::Vector4f& vm = m.model_vertex[mi];
          const Eigen::Vector4f& nm = m.model_normal[mi];
          const Eigen::Vector3d vmw = vm.head<3>().cast<double>(), nmw = nm.head<3>().cast<double>();
          if (vm.w() > 0 && nm.w() > 0 && (vw - vmw).norm() < c.icp_dist_threshold_m && nw.dot(nmw) > cos_angle) {
            Eigen::Matrix<double, 6, 1> J;
            J << nmw, vw.cross(nmw);
            const double r = nmw.dot(vw - vmw);
            const double sigma = sa + sb * (v.z() - 0.4) * (v.z() - 0.4);
            accumulate(ne, J, r, row_weight * (sa / sigma) * (sa / sigma) * huber(std::abs(r) / sigma, c.icp_huber_k),
                       false);
          }
        }
      }
    }
    // Photometric term of the predicted pixel.
    if (!(rgb_weight > 0)) continue;
    const Eigen::Vector4f& vm = m.model_vertex[size_t(pix)];
    const float Im = m.model_intensity[size_t(pix)];
    if (!(vm.w() > 0) || Im < 0) continue;
    // Only textured model pixels (track_select.comp).
    const float min_gradient = c.rgb_min_gradient[size_t(m.level)] / 255.0f;
    if (min_gradient > 0) {
      const int x = pix % W, y = pix / W;
      if (x == 0 || y == 0 || x + 1 == W || y + 1 == H) continue;
      auto Im_at = [&](int xx, int yy) { return m.model_intensity[size_t(yy * W + xx)]; };
      const float l = Im_at(x - 1, y), r = Im_at(x + 1, y), u = Im_at(x, y - 1), d = Im_at(x, y + 1);
      const float gx = 0.5f * (r - l), gy = 0.5f * (d - u);
      if (std::min(std::min(l, r), std::min(u, d)) < 0 || gx * gx + gy * gy < min_gradient * min_gradient) continue;
    }
    const Eigen::Vector3d vmw = vm.head<3>().cast<double>();
    const Eigen::Vector3d p = T.inverse() * vmw;
    if (!(p.z() > 0)) continue;
    const double u = K.fx * p.x() / p.z() + K.cx, v2 = K.fy * p.y() / p.z() + K.cy;
    if (!(u >= 1 && v2 >= 1 && u < W - 2.0 && v2 < H - 2.0)) continue;
    const Eigen::Vector4f& cv = m.cur_vertex[size_t(std::lround(v2) * W + std::lround(u))];
    if (!(cv.w() > 0) || p.z() - cv.z() > c.icp_dist_threshold_m) continue;
    const int qx = int(std::floor(u)), qy = int(std::floor(v2));
    const double fx = u - qx, fy = v2 - qy;
    auto I = [&](int x, int y) { return double(m.cur_intensity[size_t(y * W + x)]); };
    double Iv = 0, gx = 0, gy = 0;
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) {
        const int x = qx + dx, y = qy + dy;
        const double w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy);
        Iv += w * I(x, y);
        gx += w * 0.5 * (I(x + 1, y) - I(x - 1, y));
        gy += w * 0.5 * (I(x, y + 1) - I(x, y - 1));
      }
    const double r = Iv - Im;
    const double iz = 1.0 / p.z();
    const Eigen::Vector3d g_cam(gx * K.fx * iz, gy * K.fy * iz, -(gx * K.fx * p.x() + gy * K.fy * p.y()) * iz * iz);
    const Eigen::Vector3d g = T.linear() * g_cam;
    Eigen::Matrix<double, 6, 1> J;
    J << -g, g.cross(vmw);
    const double si = c.intensity_sigma;
    accumulate(ne, J, r, row_weight * rgb_weight * (sa / si) * (sa / si) * huber(std::abs(r) / si, c.icp_huber_k),
               true);
  }
  if (checker) ne.count *= 2, ne.secondary_count *= 2;  // each row stands for two pixels, as on the GPU
  return ne;
}

bool applyTrackingStep(const kernels::NormalEquations& system, Eigen::Isometry3d& T) {
  if (system.count < 6) return false;
  const Eigen::Matrix<double, 6, 1> x = system.JtJ.ldlt().solve(-system.Jtr);
  if (!x.allFinite()) return false;
  Eigen::Isometry3d dT = Eigen::Isometry3d::Identity();
  const double angle = x.tail<3>().norm();
  if (angle > 1e-12) dT.linear() = Eigen::AngleAxisd(angle, x.tail<3>() / angle).toRotationMatrix();
  dT.translation() = x.head<3>();
  T = dT * T;
  return true;
}

}  // namespace vklabel::fusion
