// Kinect v1-like depth sensor model applied to exact rendered depth (see DepthNoiseConfig).
#include <cmath>
#include <random>

#include "core/synth/synth.h"

namespace vklabel::synth {

ImageF32 applyDepthNoise(const ImageF32& depth, const ImageGray8& albedo, const Intrinsics& K,
                         const DepthNoiseConfig& c, uint32_t seed) {
  if (!c.enabled) return depth;
  const int w = depth.width, h = depth.height;
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  ImageF32 out(w, h, 0.0f);
  // Smooth unit-variance noise field: Gaussian samples on a coarse grid, bilinearly
  // interpolated (normalised so the interpolated field keeps unit variance on average).
  const double cell = std::max(1.0, c.noise_correlation_px);
  const int gw = int(std::ceil(w / cell)) + 2, gh = int(std::ceil(h / cell)) + 2;
  std::vector<double> grid(size_t(gw) * gh);
  for (double& g : grid) g = gauss(rng);
  auto field = [&](int u, int v) {
    const double x = u / cell, y = v / cell;
    const int x0 = int(x), y0 = int(y);
    const double fx = x - x0, fy = y - y0;
    auto g = [&](int i, int j) { return grid[size_t(j) * gw + i]; };
    const double val = (1 - fx) * (1 - fy) * g(x0, y0) + fx * (1 - fy) * g(x0 + 1, y0) + (1 - fx) * fy * g(x0, y0 + 1) +
                       fx * fy * g(x0 + 1, y0 + 1);
    const double norm = std::sqrt((1 - fx) * (1 - fx) * (1 - fy) * (1 - fy) + fx * fx * (1 - fy) * (1 - fy) +
                                  (1 - fx) * (1 - fx) * fy * fy + fx * fx * fy * fy);
    return val / norm;
  };
  const double a_ind = std::sqrt(c.independent_fraction), a_field = std::sqrt(1.0 - c.independent_fraction);
  const double cos_grazing = std::cos(c.grazing_deg * 3.14159265358979 / 180.0);
  auto z_at = [&](int u, int v) { return (u < 0 || v < 0 || u >= w || v >= h) ? 0.0f : depth.at(u, v); };
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      // Draw every random number for every pixel so the stream (and the result) does not depend
      // on which earlier pixels were dropped.
      const double ju = gauss(rng) * c.lateral_sigma_px, jv = gauss(rng) * c.lateral_sigma_px;
      const double n_axial = gauss(rng), r_edge = uni(rng), r_dark = uni(rng), r_rand = uni(rng);
      const int su = int(std::lround(u + ju)), sv = int(std::lround(v + jv));
      const double z = z_at(su, sv);
      if (z <= 0.0 || z < c.range_min_m || z > c.range_max_m) continue;
      // Edges: a depth jump to any 4-neighbour.
      double jump = 0.0;
      for (auto [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const double zn = z_at(su + du, sv + dv);
        jump = std::max(jump, zn > 0 ? std::abs(zn - z) : c.edge_threshold_m * 2);
      }
      if (jump > c.edge_threshold_m && r_edge < c.edge_dropout) continue;
      if (!albedo.empty() && albedo.at(std::clamp(su, 0, w - 1), std::clamp(sv, 0, h - 1)) < c.dark_albedo * 255.0 &&
          r_dark < c.dark_dropout)
        continue;
      if (r_rand < c.random_dropout) continue;
      // Grazing incidence (and shiny surfaces seen at grazing angles) return nothing.
      const double zx = z_at(su + 1, sv), zy = z_at(su, sv + 1);
      if (zx > 0 && zy > 0) {
        const Eigen::Vector3d p((su - K.cx) / K.fx * z, (sv - K.cy) / K.fy * z, z);
        const Eigen::Vector3d px((su + 1 - K.cx) / K.fx * zx, (sv - K.cy) / K.fy * zx, zx);
        const Eigen::Vector3d py((su - K.cx) / K.fx * zy, (sv + 1 - K.cy) / K.fy * zy, zy);
        const Eigen::Vector3d n = (px - p).cross(py - p).normalized();
        if (std::abs(n.dot(p.normalized())) < cos_grazing) continue;
      }
      const double sigma = c.axial_a + c.axial_b * (z - c.axial_z0) * (z - c.axial_z0);
      const double zn = z + sigma * (a_field * field(u, v) + a_ind * n_axial);
      if (zn <= 0) continue;
      // Disparity quantisation: the sensor measures disparity in 1/8 pixel steps.
      const double disparity = std::round(c.focal_baseline_px_m / zn / c.disparity_step_px) * c.disparity_step_px;
      if (disparity <= 0) continue;
      out.at(u, v) = float(c.focal_baseline_px_m / disparity);
    }
  return out;
}

}  // namespace vklabel::synth
