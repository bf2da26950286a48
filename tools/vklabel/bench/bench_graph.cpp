// vklabel bench graph: the deformation graph's solve (DeformationGraph::optimise, the "graph
// solve (CPU)" step of a loop event) on the problems of tests/fusion/loop/deformation_test.cpp
// and on one the size of a LoopRoom event (256 nodes, ~1000 constraints), CPU only: no GPU and
// no data, so it runs anywhere and on the device machines as it does on a laptop.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Geometry>

#include "core/fusion/loop/deformation_graph.h"
#include "core/types/error.h"
#include "tools/vklabel/bench/bench.h"

namespace vklabel::cli {

namespace {

using fusion::DeformationConstraint;
using fusion::DeformationGraph;

struct GraphBenchOptions {
  std::string problem = "all";
  int repeats = 20;
};

struct Problem {
  std::string name, what;
  std::vector<Eigen::Vector3d> points;
  std::vector<uint32_t> times;
  std::vector<DeformationConstraint> constraints;
  // Stored as the tests store them, in single precision (as the map does).
  void add(const Eigen::Vector3d& p, uint32_t time) { points.push_back(p.cast<float>().cast<double>()), times.push_back(time); }
};

// The graph GraphSampler::nodes samples from a map: nodeSampleRanks over the points ordered by
// creation time, then position.
DeformationGraph graphOf(const Problem& p) {
  std::vector<size_t> order(p.points.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const Eigen::Vector3d &pa = p.points[a], &pb = p.points[b];
    return std::make_tuple(p.times[a], pa.x(), pa.y(), pa.z()) < std::make_tuple(p.times[b], pb.x(), pb.y(), pb.z());
  });
  std::vector<fusion::DeformationNode> nodes;
  for (uint32_t r : fusion::nodeSampleRanks(uint32_t(p.points.size()), fusion::DeformationConfig{}.max_nodes))
    nodes.push_back({p.points[order[r]], p.times[order[r]]});
  return DeformationGraph(std::move(nodes));
}

// deformation_test.cpp's BentPlank: a 2 m plank scanned along x, bent by 10 degrees beyond
// x = 1 m; every 7th point says where it belongs on the straight plank.
Problem plank() {
  Problem p{"plank", "bent plank, every 7th point constrained", {}, {}, {}};
  std::vector<Eigen::Vector3d> straight;
  for (int i = 0; i <= 200; ++i)
    for (int j = 0; j <= 10; ++j) {
      const Eigen::Vector3d s(0.01 * i, 0.02 * j, 0.001 * ((i * 7 + j * 3) % 5));
      const Eigen::AngleAxisd R(10.0 * M_PI / 180.0 * std::max(0.0, s.x() - 1.0), Eigen::Vector3d::UnitZ());
      p.add(R * (s - Eigen::Vector3d(1, 0, 0)) + Eigen::Vector3d(1, 0, 0), uint32_t(i));
      straight.push_back(s.cast<float>().cast<double>());
    }
  for (size_t i = 0; i < p.points.size(); i += 7) p.constraints.push_back({p.points[i], p.times[i], straight[i]});
  return p;
}

// deformation_test.cpp's overlapping surfaces: a wall seen at times 0-99 (pinned) and again
// 1 cm in front at times 1000-1099 (moved 2 cm), a strip 5 m away in between; every 5th point.
Problem overlap() {
  Problem p{"overlap", "one wall seen twice, 1000 frames apart", {}, {}, {}};
  for (int t = 100; t < 1000; ++t)
    for (int k = 0; k < 9; ++k) p.add(Eigen::Vector3f(5.0f + 0.01f * float(k), 0.001f * float(t), 1.0f).cast<double>(), uint32_t(t));
  for (int t = 0; t < 100; ++t)
    for (int k = 0; k < 20; ++k) {
      const float x = 0.01f * float(k) + 0.002f * float(t % 10), y = 0.01f * float(t / 10);
      p.add(Eigen::Vector3f(x, y, 1.0f).cast<double>(), uint32_t(t));
      p.add(Eigen::Vector3f(x, y, 0.99f).cast<double>(), uint32_t(1000 + t));
    }
  for (size_t i = 0; i < p.points.size(); i += 5)
    p.constraints.push_back({p.points[i], p.times[i], p.points[i] + Eigen::Vector3d(0, 0, p.times[i] >= 1000 ? 0.02 : 0.0)});
  return p;
}

// deformation_test.cpp's HalfTurn: a camera turning on the spot before a cylindrical wall; the
// wall of frames >= 150 moves by 1 degree and 2.2 cm, that of frames < 30 stays (20 steps).
Problem halfTurn() {
  Problem p{"halfturn", "half a turn, both ends constrained", {}, {}, {}};
  for (int a = 0; a < 180; ++a)
    for (int k = 0; k < 40; ++k) {
      const double az = (a + 0.025 * k) * M_PI / 180.0;
      p.add({-1.5 * std::sin(az), -0.5f + 0.025f * float(k), 1.5 * std::cos(az)}, uint32_t(a));
    }
  Eigen::Isometry3d fix = Eigen::Isometry3d::Identity();
  fix.linear() = Eigen::AngleAxisd(M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  fix.translation() << 0.02, 0.0, -0.01;
  for (size_t i = 0; i < p.points.size(); i += 7) {
    if (p.times[i] < 30) p.constraints.push_back({p.points[i], p.times[i], p.points[i]});
    if (p.times[i] >= 150) p.constraints.push_back({p.points[i], p.times[i], fix * p.points[i]});
  }
  return p;
}

// A loop event the size of LoopRoom's: a full turn on the spot before a wall 2 m away, the wall
// at azimuth a seen at frame a; frames 330-359 see the wall of frames 0-29 again, drifted by
// 15 mm and 2.75 degrees. Constraints as LoopCloser makes them on its 32 x 16 grid: in each cell
// the late surfel goes where the registration puts it, the early one is pinned.
Problem loop() {
  Problem p{"loop", "LoopRoom-sized loop event", {}, {}, {}};
  auto wall = [](double az_deg, double height) {
    const double az = az_deg * M_PI / 180.0;
    return Eigen::Vector3d(-2.0 * std::sin(az), height, 2.0 * std::cos(az));
  };
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();
  correction.linear() = Eigen::AngleAxisd(2.75 * M_PI / 180.0, Eigen::Vector3d(0.3, 1.0, 0.2).normalized()).toRotationMatrix();
  correction.translation() << 0.012, -0.004, 0.008;
  const Eigen::Isometry3d drift = correction.inverse();
  for (int a = 0; a < 330; ++a)
    for (int k = 0; k < 40; ++k) p.add(wall(a + 0.025 * k, -0.8 + 0.04 * k), uint32_t(a));
  for (int a = 0; a < 30; ++a)
    for (int k = 0; k < 40; ++k) p.add(drift * wall(a + 0.025 * k, -0.8 + 0.04 * k), uint32_t(330 + a));
  std::mt19937 rng(25);
  std::uniform_real_distribution<double> jitter(0.0, 1.0);
  for (int cx = 0; cx < 32; ++cx)
    for (int cy = 0; cy < 16; ++cy) {
      const double az = (cx + jitter(rng)) * 30.0 / 32.0, height = -0.8 + (cy + jitter(rng)) * 1.6 / 16.0;
      const Eigen::Vector3d early = wall(az, height);
      p.constraints.push_back({drift * early, uint32_t(330 + az), early});
      p.constraints.push_back({early, uint32_t(az), early});
    }
  return p;
}

double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

void benchGraph(const GraphBenchOptions& o) {
  std::vector<Problem> problems;
  for (auto make : {plank, overlap, halfTurn, loop}) {
    Problem p = make();
    if (o.problem == "all" || o.problem == p.name) problems.push_back(std::move(p));
  }
  std::string load = "unknown";
  if (std::ifstream f("/proc/loadavg"); f) f >> load;
  std::printf("bench graph: DeformationGraph::optimise on the CPU, %d repeats (median), load average %s\n", o.repeats,
              load.c_str());
  for (const Problem& p : problems) {
    const DeformationGraph graph = graphOf(p);
    std::vector<double> wall_ms, cpu_ms;
    fusion::DeformationSolve solve;
    for (int k = 0; k < o.repeats + 1; ++k) {
      DeformationGraph g = graph;
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = threadCpuMs();
      solve = g.optimise(p.constraints);
      const double cpu = threadCpuMs() - c0;
      const double wall = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (k > 0) wall_ms.push_back(wall), cpu_ms.push_back(cpu);  // the first run warms caches
    }
    VKL_CHECK(solve.usable) << "bench graph: the " << p.name << " problem's solve failed";
    std::printf("  %-9s %3zu nodes, %4zu constraints (%s): %2d steps, cost %.4g -> %.3g, max constraint error %.3f mm\n",
                p.name.c_str(), graph.nodes().size(), solve.constraints, p.what.c_str(), solve.iterations,
                solve.initial_cost, solve.final_cost, solve.max_constraint_error_m * 1e3);
    std::printf("  %-9s wall %8.2f ms median (min %.2f), thread CPU %8.2f ms median\n", "", median(wall_ms),
                *std::min_element(wall_ms.begin(), wall_ms.end()), median(cpu_ms));
  }
}

}  // namespace

void registerBenchGraph(CLI::App& bench, const GlobalOptions&) {
  auto o = std::make_shared<GraphBenchOptions>();
  CLI::App* b = bench.add_subcommand(
      "graph", "Time the deformation graph's solve (the CPU step of a loop event) on synthetic loops (CPU only)");
  b->add_option("--problem", o->problem, "One problem (loop: a LoopRoom-sized event), or all")
      ->check(CLI::IsMember({"all", "plank", "overlap", "halfturn", "loop"}))
      ->capture_default_str();
  b->add_option("--repeats", o->repeats, "Timed repetitions (median reported)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  b->callback([o] { benchGraph(*o); });
}

}  // namespace vklabel::cli
