#include "core/align/color_fit.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>

#include "core/types/error.h"
#include "core/util/thread_pool.h"

namespace vklabel::align {

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

// T moved by x = (rotation vector, rad; translation, m) in the object frame.
Eigen::Isometry3d moved(const Eigen::Isometry3d& T, const Vector6d& x) {
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  const double angle = x.head<3>().norm();
  if (angle > 0) D.linear() = Eigen::AngleAxisd(angle, x.head<3>() / angle).toRotationMatrix();
  D.translation() = x.tail<3>();
  return T * D;
}

// Which histogram a window pixel feeds.
constexpr uint8_t kBackground = 0, kObject = 1, kUnused = 2;

// One view's per-pixel costs under a pair of histograms: a pixel adds `background` when the mesh
// does not cover it and `background + delta` when it does, so a pose costs the constant plus the
// deltas of the covered pixels.
struct ViewCosts {
  std::vector<float> delta;  // 0 where excluded
  double background = 0.0;
  size_t counted = 0;
  SilhouetteBuffers silhouette;
};

class ColorCost {
 public:
  ColorCost(const SilhouetteMesh& mesh, const std::vector<ColorView>& views, const ColorFitOptions& o)
      : mesh_(mesh), views_(views), options_(o), costs_(views.size()) {}

  // Histograms of the colours inside and outside the silhouette at T_world_object, over all
  // views, as per-pixel costs.
  void takeHistograms(const Eigen::Isometry3d& T_world_object) {
    std::vector<std::vector<uint8_t>> regions(views_.size());
    for (size_t k = 0; k < views_.size(); ++k) {
      regions[k].assign(views_[k].box.pixels(), kBackground);
      for (uint32_t i : cover(k, T_world_object)) regions[k][i] = kObject;
    }
    takeHistograms(regions);
  }

  // The same from a region per window pixel (kObject, kBackground, kUnused), as negative log
  // posteriors (+1 per bin against empty bins); excluded pixels count for neither.
  void takeHistograms(const std::vector<std::vector<uint8_t>>& regions) {
    const size_t bins = size_t(options_.bins_per_channel) * options_.bins_per_channel * options_.bins_per_channel;
    std::vector<double> object(bins, 1.0), background(bins, 1.0);
    for (size_t k = 0; k < views_.size(); ++k) {
      const ColorView& v = views_[k];
      for (size_t i = 0; i < v.box.pixels(); ++i)
        if (!v.excluded[i] && regions[k][i] != kUnused)
          (regions[k][i] == kObject ? object : background)[v.bins[i]] += 1.0;
    }
    const double n_object = std::accumulate(object.begin(), object.end(), 0.0);
    const double n_background = std::accumulate(background.begin(), background.end(), 0.0);
    std::vector<float> cost_object(bins), cost_background(bins);
    for (size_t b = 0; b < bins; ++b) {
      const double p_o = object[b] / n_object, p_b = background[b] / n_background;
      cost_object[b] = float(-std::log(p_o / (p_o + p_b)));
      cost_background[b] = float(-std::log(p_b / (p_o + p_b)));
    }
    pixels_ = 0;
    for (size_t k = 0; k < views_.size(); ++k) {
      const ColorView& v = views_[k];
      ViewCosts& c = costs_[k];
      c.delta.assign(v.box.pixels(), 0.0f);
      c.background = 0.0;
      c.counted = 0;
      for (size_t i = 0; i < v.box.pixels(); ++i) {
        if (v.excluded[i]) continue;
        c.delta[i] = cost_object[v.bins[i]] - cost_background[v.bins[i]];
        c.background += cost_background[v.bins[i]];
        ++c.counted;
      }
      pixels_ += c.counted;
    }
  }

  // Which of two poses' outlines the colours favour where they differ (contestOutlines).
  OutlineContest contest(const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b) {
    // Region codes per pixel: bit 0 = covered at T_a, bit 1 = covered at T_b.
    std::vector<std::vector<uint8_t>> covered(views_.size()), regions(views_.size());
    for (size_t k = 0; k < views_.size(); ++k) {
      covered[k].assign(views_[k].box.pixels(), 0);
      for (uint32_t i : cover(k, T_a)) covered[k][i] |= 1;
      for (uint32_t i : cover(k, T_b)) covered[k][i] |= 2;
      regions[k].resize(covered[k].size());
      for (size_t i = 0; i < covered[k].size(); ++i)
        regions[k][i] = covered[k][i] == 3 ? kObject : covered[k][i] == 0 ? kBackground : kUnused;
    }
    takeHistograms(regions);  // from where both agree, so that neither pose's own mask decides
    OutlineContest c;
    double sum = 0.0;
    for (size_t k = 0; k < views_.size(); ++k)
      for (size_t i = 0; i < covered[k].size(); ++i) {
        if (views_[k].excluded[i] || covered[k][i] == 0) continue;
        ++c.covered;
        if (covered[k][i] == 3) continue;
        ++c.disputed;
        // Object at T_a only: cost(b) - cost(a) = background - object = -delta; at T_b only, +delta.
        sum += covered[k][i] == 1 ? -costs_[k].delta[i] : costs_[k].delta[i];
      }
    c.evidence = c.disputed ? sum / double(c.disputed) : 0.0;
    return c;
  }

  // Mean cost per counted pixel at T_world_object.
  double operator()(const Eigen::Isometry3d& T_world_object) {
    ++evaluations_;
    std::vector<double> per_view(views_.size(), 0.0);
    util::parallelChunks(views_.size(), util::workerCount(options_.threads, views_.size(), 2),
                         [&](size_t begin, size_t end, int) {
                           for (size_t k = begin; k < end; ++k) {
                             double sum = costs_[k].background;
                             for (uint32_t i : cover(k, T_world_object)) sum += costs_[k].delta[i];
                             per_view[k] = sum;
                           }
                         });
    return std::accumulate(per_view.begin(), per_view.end(), 0.0) / double(std::max<size_t>(pixels_, 1));
  }

  size_t pixels() const { return pixels_; }
  int evaluations() const { return evaluations_; }

 private:
  // The window pixels of view k the mesh covers at T_world_object.
  const std::vector<uint32_t>& cover(size_t k, const Eigen::Isometry3d& T_world_object) {
    const ColorView& v = views_[k];
    const Eigen::Isometry3f T_camera_object = (v.T_world_camera.inverse() * T_world_object).cast<float>();
    return rasterSilhouette(mesh_, T_camera_object, v.intrinsics, v.box, costs_[k].silhouette);
  }

  const SilhouetteMesh& mesh_;
  const std::vector<ColorView>& views_;
  ColorFitOptions options_;
  std::vector<ViewCosts> costs_;
  size_t pixels_ = 0;
  int evaluations_ = 0;
};

// Nelder-Mead (reflection 1, expansion 2, contraction 1/2, shrink 1/2) from x = 0 with the
// initial simplex `steps` along each axis, until `iterations` or every vertex lies within
// `tolerance` of the best on each axis (the cost is flat below a pixel's worth of motion);
// returns the best vertex and its cost.
std::pair<Vector6d, double> nelderMead(const std::function<double(const Vector6d&)>& cost, const Vector6d& steps,
                                       const Vector6d& tolerance, int iterations) {
  std::vector<Vector6d> x(7, Vector6d::Zero());
  for (int k = 0; k < 6; ++k) x[size_t(k) + 1][k] = steps[k];
  std::vector<double> f(7);
  for (size_t k = 0; k < 7; ++k) f[k] = cost(x[k]);
  std::vector<size_t> order(7);
  for (int it = 0; it < iterations; ++it) {
    std::iota(order.begin(), order.end(), size_t(0));
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return f[a] < f[b]; });
    const size_t best = order[0], worst = order[6], second_worst = order[5];
    bool converged = true;
    for (size_t k = 0; k < 7 && converged; ++k)
      converged = ((x[k] - x[best]).cwiseAbs().array() <= tolerance.array()).all();
    if (converged) break;
    Vector6d centroid = Vector6d::Zero();
    for (size_t k = 0; k < 6; ++k) centroid += x[order[k]] / 6.0;
    const Vector6d reflected = 2.0 * centroid - x[worst];
    const double f_reflected = cost(reflected);
    if (f_reflected < f[best]) {
      const Vector6d expanded = 3.0 * centroid - 2.0 * x[worst];
      const double f_expanded = cost(expanded);
      if (f_expanded < f_reflected) x[worst] = expanded, f[worst] = f_expanded;
      else x[worst] = reflected, f[worst] = f_reflected;
    } else if (f_reflected < f[second_worst]) {
      x[worst] = reflected, f[worst] = f_reflected;
    } else {
      const Vector6d contracted = 0.5 * (centroid + x[worst]);
      const double f_contracted = cost(contracted);
      if (f_contracted < f[worst]) {
        x[worst] = contracted, f[worst] = f_contracted;
      } else {
        for (size_t k = 0; k < 7; ++k)
          if (k != best) x[k] = 0.5 * (x[k] + x[best]), f[k] = cost(x[k]);
      }
    }
  }
  const size_t best = size_t(std::min_element(f.begin(), f.end()) - f.begin());
  return {x[best], f[best]};
}

void checkBins(const ColorFitOptions& o) {
  VKL_CHECK(o.bins_per_channel >= 2 && o.bins_per_channel <= 32)
      << "color fit: bins per channel must be 2..32, got " << o.bins_per_channel;
}

}  // namespace

uint16_t colorBin(const uint8_t* rgb, int bins_per_channel) {
  const int n = bins_per_channel;
  return uint16_t((rgb[0] * n / 256 * n + rgb[1] * n / 256) * n + rgb[2] * n / 256);
}

std::vector<uint16_t> colorBins(const ImageRgb8& image, const PixelBox& box, int bins_per_channel) {
  std::vector<uint16_t> bins(box.pixels());
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x)
      bins[size_t(y) * size_t(box.width) + size_t(x)] = colorBin(&image.at(box.u0 + x, box.v0 + y), bins_per_channel);
  return bins;
}

ColorFit fitColor(const SilhouetteMesh& mesh, const std::vector<ColorView>& views,
                  const Eigen::Isometry3d& T_world_object_start, const ColorFitOptions& o) {
  checkBins(o);
  for (const ColorView& v : views)
    VKL_CHECK(v.bins.size() == v.box.pixels() && v.excluded.size() == v.box.pixels())
        << "color fit: frame " << v.frame << ": the window's bins or exclusions do not match its size";
  ColorCost cost(mesh, views, o);
  const double step_rad = o.step_deg * M_PI / 180.0;
  Vector6d steps, tolerance;
  steps << step_rad, step_rad, step_rad, o.step_m, o.step_m, o.step_m;
  tolerance = steps * o.tolerance;
  ColorFit fit;
  fit.T_world_object = T_world_object_start;
  for (int round = 0; round < std::max(1, o.rounds); ++round) {
    cost.takeHistograms(fit.T_world_object);
    VKL_CHECK(cost.pixels() > 0) << "color fit: no pixel to fit against (no view sees the object)";
    const Eigen::Isometry3d T_round = fit.T_world_object;
    const auto [x, f] =
        nelderMead([&](const Vector6d& dx) { return cost(moved(T_round, dx)); }, steps, tolerance, o.iterations);
    fit.T_world_object = moved(T_round, x);
    fit.end_cost = f;
  }
  // Both costs under the last histograms, so that they compare.
  fit.start_cost = cost(T_world_object_start);
  fit.pixels = cost.pixels();
  fit.evaluations = cost.evaluations();
  return fit;
}

OutlineContest contestOutlines(const SilhouetteMesh& mesh, const std::vector<ColorView>& views,
                               const Eigen::Isometry3d& T_world_object_a, const Eigen::Isometry3d& T_world_object_b,
                               const ColorFitOptions& options) {
  checkBins(options);
  return ColorCost(mesh, views, options).contest(T_world_object_a, T_world_object_b);
}

}  // namespace vklabel::align
