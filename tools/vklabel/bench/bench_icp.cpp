// vklabel bench icp: the alignment's ICP refinement (core/align) on one YCB object against a
// cropped scene of ~50k points, CPU wall time. The scene is the object's own surface as a fused map
// would hold it: the part three cameras above the table see, resampled densely, with sensor-like
// noise, at a known pose; ICP starts where a 3-point landmark fit leaves it (5 mm, 3 degrees off).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>
#include <thread>
#include <vector>

#include "core/align/icp.h"
#include "core/align/model.h"
#include "core/align/quality.h"
#include "core/mesh/mesh_io.h"
#include "core/mesh/sampling.h"
#include "core/types/error.h"
#include "tools/vklabel/bench/bench.h"

namespace vklabel::cli {

namespace {

struct IcpBenchOptions {
  std::string models;
  std::string object = "003_cracker_box";
  size_t points = 50000;
  int repeats = 20;
  double noise_m = 0.0015;
  bool all_points = false;  // ICP on every scene point instead of the default random subset
};

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

void benchIcp(const IcpBenchOptions& o) {
  VKL_CHECK(!o.models.empty()) << "bench icp: give --models (the ycb-models folder)";
  const std::string path = (std::filesystem::path(o.models) / o.object / "textured.obj").string();
  const Mesh mesh = mesh::loadMesh(path);

  auto t0 = Clock::now();
  const align::ModelCloud model = align::makeModelCloud(mesh);
  const double prep_ms = msSince(t0);

  // The cropped scene: surface facing three cameras 0.7 m away around and above the object,
  // sampled at the spacing that yields about `points` points, with Gaussian noise along the normal.
  const Eigen::Vector3d c = model.centroid;
  const std::vector<Eigen::Vector3d> eyes = {c + Eigen::Vector3d(0.6, 0.0, 0.35), c + Eigen::Vector3d(-0.3, 0.52, 0.35),
                                             c + Eigen::Vector3d(-0.3, -0.52, 0.35)};
  std::vector<Eigen::Vector3f> visible;
  for (double spacing = 0.001;; spacing *= 0.8) {
    visible.clear();
    for (const SurfacePoint& s : mesh::sampleSurface(mesh, spacing, 99)) {
      bool seen = false;
      for (const Eigen::Vector3d& e : eyes)
        seen = seen || s.normal.cast<double>().dot(e - s.position.cast<double>()) > 0;
      if (seen) visible.push_back(s.position);
    }
    if (visible.size() >= o.points) break;
  }
  std::mt19937 rng(5);
  std::shuffle(visible.begin(), visible.end(), rng);
  visible.resize(o.points);
  std::normal_distribution<float> noise(0.0f, float(o.noise_m));
  Eigen::Isometry3d T_gt = Eigen::Isometry3d::Identity();
  T_gt.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 0.3, 1.0).normalized()).toRotationMatrix();
  T_gt.translation() << 0.1, -0.2, 0.05;
  std::vector<Eigen::Vector3f> scene;
  scene.reserve(visible.size());
  for (const Eigen::Vector3f& p : visible)
    scene.push_back((T_gt.cast<float>() * p) + Eigen::Vector3f(noise(rng), noise(rng), noise(rng)));
  Eigen::Isometry3d T0 = T_gt;
  T0.linear() = T_gt.linear() *
                Eigen::AngleAxisd(3.0 * M_PI / 180.0, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  T0.translation() += Eigen::Vector3d(0.003, -0.004, 0.0);

  align::IcpOptions icp_options;
  if (o.all_points) icp_options.max_points = 0;
  std::vector<double> icp_ms, quality_ms;
  align::IcpResult r;
  for (int k = 0; k < o.repeats + 1; ++k) {
    t0 = Clock::now();
    r = align::icp(scene, model, T0, icp_options);
    const double ms = msSince(t0);
    t0 = Clock::now();
    const align::Residuals q = align::residuals(scene, model, r.T_world_object, 0.005);
    (void)q;
    if (k > 0) icp_ms.push_back(ms), quality_ms.push_back(msSince(t0));  // the first run warms caches
  }
  const Eigen::Isometry3d d = T_gt.inverse() * r.T_world_object;
  std::printf(
      "bench icp: %s (%zu triangles, %zu model samples at %.0f mm) vs %zu scene points (noise %.1f mm), "
      "%d repeats, %u hardware threads\n",
      o.object.c_str(), mesh.triangles.size(), model.samples.size(), model.spacing * 1000, scene.size(),
      o.noise_m * 1000, o.repeats, std::thread::hardware_concurrency());
  std::printf("  model preparation   %8.2f ms  (once per mesh: sampling, KD-tree, colours)\n", prep_ms);
  std::printf("  ICP                 %8.2f ms  median (min %.2f), %d iterations over %zu levels, %zu points sampled\n",
              median(icp_ms), *std::min_element(icp_ms.begin(), icp_ms.end()), r.iterations,
              icp_options.max_distances_m.size(),
              icp_options.max_points ? std::min(scene.size(), icp_options.max_points) : scene.size());
  std::printf("  residuals (all pts) %8.2f ms  median\n", median(quality_ms));
  std::printf("  pose error          %8.3f mm, %.3f deg; RMSE %.2f mm\n", d.translation().norm() * 1000,
              Eigen::AngleAxisd(d.linear()).angle() * 180 / M_PI, r.rmse_m * 1000);
}

}  // namespace

void registerBenchIcp(CLI::App& bench, const GlobalOptions&) {
  auto o = std::make_shared<IcpBenchOptions>();
  CLI::App* b = bench.add_subcommand("icp",
                                     "Time the alignment ICP: one YCB object against a cropped scene of ~50k "
                                     "points (CPU)");
  b->add_option("--models", o->models, "Folder of <object>/textured.obj (e.g. ../shared/data/ycb-models)")->required();
  b->add_option("--object", o->object, "Object to align");
  b->add_option("--points", o->points, "Scene points in the crop")->check(CLI::Range(100, 10000000));
  b->add_option("--repeats", o->repeats, "Timed repetitions (median reported)")->check(CLI::Range(1, 100000));
  b->add_option("--noise", o->noise_m, "Scene noise sigma per axis (m)")->check(CLI::NonNegativeNumber);
  b->add_flag("--all-points", o->all_points, "ICP on every scene point (default: a random 3000 per level)");
  b->callback([o] { benchIcp(*o); });
}

}  // namespace vklabel::cli
