// Object placement on the table and camera paths.
#include <cmath>
#include <random>

#include "core/synth/synth.h"
#include "core/types/error.h"

namespace vklabel::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Camera pose looking from `eye` at `target`, world z up, OpenCV axes (x right, y down, z forward).
Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, double roll) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.linear() = T.linear() * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = eye;
  return T;
}

// Sum of a few sinusoids with random phases: smooth, hand-like motion in [-1, 1].
struct Wobble {
  double freq[3], phase[3], weight[3];
  explicit Wobble(std::mt19937& rng) {
    std::uniform_real_distribution<double> f(0.2, 1.2), ph(0.0, 2 * kPi);
    for (int i = 0; i < 3; ++i) {
      freq[i] = f(rng) * (i + 1);
      phase[i] = ph(rng);
      weight[i] = 1.0 / (i + 1);
    }
  }
  double at(double t) const {
    double s = 0, wsum = 0;
    for (int i = 0; i < 3; ++i) s += weight[i] * std::sin(2 * kPi * freq[i] * t + phase[i]), wsum += weight[i];
    return s / wsum;
  }
};

double ease(double s) { return 0.5 - 0.5 * std::cos(kPi * std::clamp(s, 0.0, 1.0)); }

}  // namespace

Trajectory handHeldPath(const SynthConfig& c, const Eigen::Vector3d& target) {
  std::mt19937 rng(c.seed * 7919u + 11u);
  std::uniform_real_distribution<double> start(0.0, 2 * kPi);
  const double az0 = start(rng);
  Wobble wx(rng), wy(rng), wz(rng), wt(rng), wr(rng);
  Trajectory traj;
  const double duration = c.frames / c.fps;
  for (int i = 0; i < c.frames; ++i) {
    const double t = i / c.fps;
    const double s = c.frames > 1 ? double(i) / (c.frames - 1) : 0.0;
    const double az = az0 + c.orbit_degrees * kPi / 180.0 * ease(s);
    const double el = (c.elevation_deg + 8.0 * std::sin(2 * kPi * s)) * kPi / 180.0;
    Eigen::Vector3d eye = target + c.orbit_radius_m * Eigen::Vector3d(std::cos(el) * std::cos(az),
                                                                        std::cos(el) * std::sin(az), std::sin(el));
    eye += c.wobble_m * Eigen::Vector3d(wx.at(t), wy.at(t), wz.at(t));
    const Eigen::Vector3d look = target + 0.03 * Eigen::Vector3d(wt.at(t + 3), wt.at(t + 7), 0.0);
    traj.poses.push_back({t, lookAt(eye, look, 0.04 * wr.at(t))});
  }
  (void)duration;
  return traj;
}

Trajectory robotScanPath(const SynthConfig& c, const Eigen::Vector3d& target) {
  // Three elevation rings swept back and forth, joined by vertical moves: a raster over the
  // hemisphere at constant angular speed, as an arm-mounted camera would scan.
  const double els[3] = {c.elevation_deg - 15.0, c.elevation_deg, c.elevation_deg + 15.0};
  const double sweep = c.orbit_degrees;
  std::vector<Eigen::Vector2d> waypoints;  // (azimuth, elevation) degrees
  for (int r = 0; r < 3; ++r) {
    const double a0 = (r % 2 == 0) ? 0.0 : sweep, a1 = (r % 2 == 0) ? sweep : 0.0;
    waypoints.emplace_back(a0, els[r]);
    waypoints.emplace_back(a1, els[r]);
  }
  std::vector<double> cum{0.0};
  for (size_t i = 1; i < waypoints.size(); ++i) cum.push_back(cum.back() + (waypoints[i] - waypoints[i - 1]).norm());
  Trajectory traj;
  for (int i = 0; i < c.frames; ++i) {
    const double s = (c.frames > 1 ? double(i) / (c.frames - 1) : 0.0) * cum.back();
    size_t k = 1;
    while (k + 1 < cum.size() && cum[k] < s) ++k;
    const double f = (s - cum[k - 1]) / std::max(cum[k] - cum[k - 1], 1e-9);
    const Eigen::Vector2d ae = waypoints[k - 1] + f * (waypoints[k] - waypoints[k - 1]);
    const double az = ae.x() * kPi / 180.0, el = ae.y() * kPi / 180.0;
    const Eigen::Vector3d eye =
        target + c.orbit_radius_m * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    traj.poses.push_back({i / c.fps, lookAt(eye, target, 0.0)});
  }
  return traj;
}

SynthLayout makeLayout(const SynthConfig& c, const std::vector<const Mesh*>& meshes) {
  VKL_CHECK(c.frames >= 1) << "synth: --frames must be at least 1";
  VKL_CHECK(c.fps > 0) << "synth: --fps must be positive";
  SynthLayout layout;
  layout.table_size = Eigen::Vector2d(1.0, 0.8);
  layout.T_world_table = Eigen::Isometry3d::Identity();  // world = table-top frame, z up
  std::mt19937 rng(c.seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  struct Disc {
    Eigen::Vector2d centre;
    double radius;
  };
  std::vector<Disc> placed;
  const double margin = 0.05;
  // Conservative footprint: a disc around the rotated XY bounding box, so discs that do not
  // overlap guarantee meshes that do not interpenetrate.
  for (size_t i = 0; i < meshes.size(); ++i) {
    const Mesh& m = *meshes[i];
    Eigen::Vector3f lo = m.positions.front(), hi = lo;
    for (const auto& p : m.positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const Eigen::Vector2d centre_obj = ((lo + hi) / 2).head<2>().cast<double>();
    const double radius = 0.5 * (hi - lo).head<2>().cast<double>().norm() + 0.005;
    bool ok = false;
    for (int attempt = 0; attempt < 2000 && !ok; ++attempt) {
      const double yaw = uni(rng) * 2 * kPi;
      const Eigen::Rotation2Dd R(yaw);
      // Keep the cluster near the centre so every view sees most objects.
      const double spread = 0.5 * std::min(layout.table_size.x(), layout.table_size.y()) - margin - radius;
      if (spread <= 0) break;
      const Eigen::Vector2d pos((uni(rng) * 2 - 1) * (spread + 0.5 * (layout.table_size.x() - layout.table_size.y())),
                                (uni(rng) * 2 - 1) * spread);
      const Eigen::Vector2d centre = pos + R * centre_obj;
      bool clear = true;
      for (const Disc& d : placed) clear = clear && (d.centre - centre).norm() > d.radius + radius + 0.01;
      if (!clear) continue;
      placed.push_back({centre, radius});
      ObjectInstance o;
      o.object = m.name;
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      T.translation() << pos.x(), pos.y(), -double(lo.z());  // resting on the table top (z = 0)
      o.T_world_object = T;
      layout.objects.push_back(o);
      ok = true;
    }
    VKL_CHECK(ok) << "synth: cannot place object " << i + 1 << " ('" << m.name << "') on the "
                  << layout.table_size.x() << " x " << layout.table_size.y() << " m table without overlap; use fewer objects";
  }
  Eigen::Vector3d target(0, 0, 0.05);
  layout.trajectory = c.path == PathKind::HandHeld ? handHeldPath(c, target) : robotScanPath(c, target);
  return layout;
}

void assignClasses(SynthLayout& layout, const std::vector<const ObjectClass*>& classes) {
  VKL_CHECK(classes.size() == layout.objects.size())
      << "synth: " << classes.size() << " classes for " << layout.objects.size() << " placed objects";
  for (size_t k = 0; k < layout.objects.size(); ++k) {
    ObjectInstance& o = layout.objects[k];
    o.object = classes[k]->name;
    o.mesh_path = classes[k]->mesh_path;
    o.class_id = classes[k]->label;
    o.instance_id = int(k + 1);
  }
}

}  // namespace vklabel::synth
