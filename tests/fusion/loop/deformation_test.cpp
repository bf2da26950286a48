// Deformation graph (graph_solver.h) on synthetic point sets, its GPU application against the CPU
// reference, and the fern keyframe database.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "core/fusion/loop/deformation_graph.h"
#include "core/fusion/loop/ferns.h"
#include "core/fusion/loop/loop_closure.h"
#include "core/fusion/layout.h"
#include "tests/fusion/loop/graph_reference.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

using fusion::DeformationConstraint;
using fusion::DeformationGraph;

// A 2 m x 0.2 m plank scanned along x (creation time grows with x), bent as rotational drift
// bends a long scan: the point at x is rotated about the z axis through x = 1 m by
// bend_deg * (x - 1) beyond x = 1 m (1 m straight, then an arc ending bend_deg off).
struct BentPlank {
  std::vector<Eigen::Vector3f> straight, bent;
  std::vector<uint32_t> times;
  explicit BentPlank(double bend_deg) {
    for (int i = 0; i <= 200; ++i)
      for (int j = 0; j <= 10; ++j) {
        const Eigen::Vector3d p(0.01 * i, 0.02 * j, 0.001 * ((i * 7 + j * 3) % 5));
        const Eigen::AngleAxisd R(bend_deg * M_PI / 180.0 * std::max(0.0, p.x() - 1.0), Eigen::Vector3d::UnitZ());
        const Eigen::Vector3d b = R * (p - Eigen::Vector3d(1, 0, 0)) + Eigen::Vector3d(1, 0, 0);
        straight.push_back(p.cast<float>());
        bent.push_back(b.cast<float>());
        times.push_back(uint32_t(i));
      }
  }
};

TEST(DeformationGraph, BentMapIsStraightenedAndConstraintsAreMet) {
  const BentPlank plank(10.0);
  DeformationGraph graph = test::graphOf(plank.bent, plank.times);
  ASSERT_EQ(graph.nodes().size(), 256u);
  // Every 7th point says where it belongs; the left half is pinned by the same rule.
  std::vector<DeformationConstraint> constraints;
  for (size_t i = 0; i < plank.bent.size(); i += 7)
    constraints.push_back({plank.bent[i].cast<double>(), plank.times[i], plank.straight[i].cast<double>()});
  const auto solve = graph.optimise(constraints);
  ASSERT_TRUE(solve.usable);
  EXPECT_LT(solve.final_cost, 1e-3 * solve.initial_cost);
  EXPECT_LT(solve.max_constraint_error_m, 2e-3);
  double max_err = 0, max_before = 0;
  for (size_t i = 0; i < plank.bent.size(); ++i) {
    const Eigen::Vector3d p = graph.deformPoint(plank.bent[i].cast<double>(),
                                                graph.weightsFor(plank.bent[i].cast<double>(), plank.times[i]));
    max_err = std::max(max_err, (p - plank.straight[i].cast<double>()).norm());
    max_before = std::max(max_before, double((plank.bent[i] - plank.straight[i]).norm()));
  }
  EXPECT_GT(max_before, 0.08) << "the bend is large";
  EXPECT_LT(max_err, 4e-3) << "every point, constrained or not, is back on the straight plank";
  // Node rotations stay rotations (E_rot).
  for (const auto& n : graph.nodes()) EXPECT_LT((n.R.transpose() * n.R - Eigen::Matrix3d::Identity()).norm(), 1e-2);
}

TEST(DeformationGraph, NodesUpToTheLastLocalLoopStayFixed) {
  // As a second local loop sees it: the plank up to x = 1.2 m (times <= 120) was made
  // consistent by the first loop and stays; constraints only on its nodes are dropped.
  const BentPlank plank(10.0);
  DeformationGraph graph = test::graphOf(plank.bent, plank.times);
  std::vector<DeformationConstraint> constraints;
  for (size_t i = 0; i < plank.bent.size(); i += 7)
    constraints.push_back({plank.bent[i].cast<double>(), plank.times[i], plank.straight[i].cast<double>()});
  const auto solve = graph.optimise(constraints, 120u);
  ASSERT_TRUE(solve.usable);
  EXPECT_GT(solve.constraints, 0u);
  EXPECT_LT(solve.constraints, constraints.size());
  for (const auto& n : graph.nodes()) {
    if (n.time > 120) continue;
    EXPECT_EQ(n.R, Eigen::Matrix3d::Identity());
    EXPECT_EQ(n.t, Eigen::Vector3d::Zero());
  }
  double max_err = 0;
  for (size_t i = 0; i < plank.bent.size(); ++i)
    if (plank.times[i] > 140) {
      const Eigen::Vector3d p = plank.bent[i].cast<double>();
      max_err = std::max(max_err, (graph.deformPoint(p, graph.weightsFor(p, plank.times[i])) - plank.straight[i].cast<double>()).norm());
    }
  EXPECT_LT(max_err, 4e-3) << "the free part is still straightened";
}

// The middle of a loop (times 100-999): a strip 5 m away from the wall seen at its ends.
void appendFarScan(std::vector<Eigen::Vector3f>& pts, std::vector<uint32_t>& times) {
  for (int t = 100; t < 1000; ++t)
    for (int k = 0; k < 9; ++k) {
      pts.push_back({5.0f + 0.01f * float(k), 0.001f * float(t), 1.0f});
      times.push_back(uint32_t(t));
    }
}

// The loop's ends see one wall: at z = 1 m at times 0-99 (20 x 10 points per 10 frames, spaced
// dx by dy, shifted by jitter per frame) and again 1 cm in front at times 1000-1099.
void appendWallTwice(std::vector<Eigen::Vector3f>& pts, std::vector<uint32_t>& times, float dx, float jitter,
                     float dy) {
  for (int t = 0; t < 100; ++t)
    for (int k = 0; k < 20; ++k) {
      const float x = dx * float(k) + jitter * float(t % 10), y = dy * float(t / 10);
      pts.push_back({x, y, 1.0f});
      times.push_back(uint32_t(t));
      pts.push_back({x, y, 0.99f});
      times.push_back(uint32_t(1000 + t));
    }
}

TEST(DeformationGraph, OverlappingSurfacesFromDifferentTimesMoveIndependently) {
  // The start and the end of a loop see the same wall: early surfels (times 0-99) are pinned,
  // late ones (times 1000-1099), 1 cm in front, must move 2 cm without dragging the early ones.
  // In between, the loop scanned something 5 m away.
  std::vector<Eigen::Vector3f> pts;
  std::vector<uint32_t> times;
  appendFarScan(pts, times);
  appendWallTwice(pts, times, 0.01f, 0.002f, 0.01f);
  DeformationGraph graph = test::graphOf(pts, times);
  std::vector<DeformationConstraint> constraints;
  const Eigen::Vector3d shift(0.0, 0.0, 0.02);
  for (size_t i = 0; i < pts.size(); i += 5) {
    const Eigen::Vector3d p = pts[i].cast<double>();
    constraints.push_back({p, times[i], times[i] >= 1000 ? Eigen::Vector3d(p + shift) : p});
  }
  const auto solve = graph.optimise(constraints);
  ASSERT_TRUE(solve.usable);
  EXPECT_LT(solve.max_constraint_error_m, 1e-3);
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d p = pts[i].cast<double>();
    const Eigen::Vector3d moved = graph.deformPoint(p, graph.weightsFor(p, times[i]));
    const Eigen::Vector3d want = times[i] >= 1000 ? Eigen::Vector3d(p + shift) : p;
    ASSERT_LT((moved - want).norm(), 1e-3) << "point " << i << " time " << times[i];
  }
}

TEST(DeformationGraph, ALoopMovesOnlyTheActiveSurfelsOfItsWindow) {
  // The loop of OverlappingSurfacesFromDifferentTimesMoveIndependently closed at frame 1100
  // (active window 200), as the constraint grid sees it: the late copy of the wall is active,
  // the early one inactive, and in some cells the active surfel is an early one the camera saw
  // again (created at times 0-99, kept active, a few mm off by fusing the drifted frames). The
  // graph attaches it to the nodes of its creation time, the nodes of the pinned early wall.
  std::vector<Eigen::Vector3f> pts;
  std::vector<uint32_t> times;
  appendFarScan(pts, times);
  appendWallTwice(pts, times, 0.01f, 0.002f, 0.01f);
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();
  correction.translation() << 0.0, 0.0, 0.02;
  std::vector<fusion::GridCell> cells;
  for (size_t i = 0; i < pts.size(); i += 5) {
    const Eigen::Vector3d p = pts[i].cast<double>();
    if (times[i] >= 1000) cells.push_back({fusion::SurfelAnchor{p, times[i]}, std::nullopt});
    if (times[i] >= 100) continue;
    fusion::GridCell c{std::nullopt, fusion::SurfelAnchor{p, times[i]}};
    if (i % 3 == 0) c.active = fusion::SurfelAnchor{p - Eigen::Vector3d(0, 0, 0.004), times[i]};
    cells.push_back(c);
  }
  const std::vector<DeformationConstraint> constraints = fusion::loopConstraints(cells, correction, 1100, 200);
  size_t moved = 0;
  for (const DeformationConstraint& c : constraints) {
    const bool pin = c.target == c.source;
    EXPECT_EQ(pin, c.time < 1000) << "time " << c.time << ": early surfels are pinned, late ones moved";
    if (pin) continue;
    EXPECT_LT((c.target - correction * c.source).norm(), 1e-12);
    ++moved;
  }
  EXPECT_GT(moved, 300u);
  DeformationGraph graph = test::graphOf(pts, times);
  const auto solve = graph.optimise(constraints);
  ASSERT_TRUE(solve.usable);
  EXPECT_LT(solve.max_constraint_error_m, 1e-3) << "the loop's constraints can be met";
  // Moving the re-observed early surfels too asks their nodes to stay and to move.
  std::vector<DeformationConstraint> all = constraints;
  for (const fusion::GridCell& c : cells)
    if (c.active && c.active->time < 100)
      all.push_back({c.active->position, c.active->time, correction * c.active->position});
  DeformationGraph naive = test::graphOf(pts, times);
  const auto conflict = naive.optimise(all);
  EXPECT_GT(conflict.max_constraint_error_m, 0.008) << "the same nodes cannot both stay and move 2 cm";
}

// A camera on the spot turning through half a turn, scanning a cylindrical wall 1.5 m around
// it: the wall at azimuth a (degrees) was created at frame a. A loop closure found that the
// wall of frames >= 150 must move by `fix` (1 degree about the vertical through the camera
// and 2.2 cm) while that of frames < 30 stays; in between, the graph interpolates.
struct HalfTurn {
  std::vector<Eigen::Vector3f> points;
  std::vector<uint32_t> times;
  static Eigen::Isometry3d fix() {
    Eigen::Isometry3d A = Eigen::Isometry3d::Identity();
    A.linear() = Eigen::AngleAxisd(M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
    A.translation() << 0.02, 0.0, -0.01;
    return A;
  }
  static Eigen::Isometry3d camera(uint32_t frame) {  // looking at azimuth `frame`, x right, y down
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(frame * M_PI / 180.0, -Eigen::Vector3d::UnitY()).toRotationMatrix();
    return T;
  }
  HalfTurn() {
    for (int a = 0; a < 180; ++a)
      for (int k = 0; k < 40; ++k) {
        const double az = (a + 0.025 * k) * M_PI / 180.0;
        points.push_back(Eigen::Vector3f(float(-1.5 * std::sin(az)), -0.5f + 0.025f * float(k), float(1.5 * std::cos(az))));
        times.push_back(uint32_t(a));
      }
  }
};

double angleDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180.0 / M_PI; }

TEST(DeformationGraph, CameraPoseFollowsTheSurfacesItSaw) {
  const HalfTurn scan;
  DeformationGraph graph = test::graphOf(scan.points, scan.times);
  std::vector<DeformationConstraint> constraints;
  for (size_t i = 0; i < scan.points.size(); i += 7) {
    const Eigen::Vector3d p = scan.points[i].cast<double>();
    if (scan.times[i] < 30) constraints.push_back({p, scan.times[i], p});
    if (scan.times[i] >= 150) constraints.push_back({p, scan.times[i], HalfTurn::fix() * p});
  }
  ASSERT_TRUE(graph.optimise(constraints).usable);
  const fusion::CameraView view{test::centredCamera(160, 120, 120), 3.0, 30};
  // Where the wall it saw (within the 30-frame window) moved rigidly, the camera moves with it.
  for (uint32_t frame : {20u, 175u}) {
    const Eigen::Isometry3d T = HalfTurn::camera(frame), want = (frame < 30 ? Eigen::Isometry3d::Identity() : HalfTurn::fix()) * T;
    const Eigen::Isometry3d got = graph.deformPose(T, frame, view);
    EXPECT_LT((got.translation() - want.translation()).norm(), 1e-3) << "frame " << frame;
    EXPECT_LT(angleDeg(got.linear() * want.linear().transpose()), 0.05) << "frame " << frame;
  }
  // In between the wall bends; the camera still sees the wall it saw where it saw it, as well
  // as a rigid motion can (the least-squares fit over the points). It is 1.5 m from its
  // nodes: a node's own rotation applied at the camera centre would move it by 2.6 cm per
  // degree of error.
  for (uint32_t frame : {60u, 90u, 120u}) {
    const Eigen::Isometry3d T = HalfTurn::camera(frame);
    std::vector<Eigen::Vector3d> seen, moved;
    for (size_t i = 0; i < scan.points.size(); ++i) {
      const Eigen::Vector3d p = scan.points[i].cast<double>(), q = T.inverse() * p;
      const double u = view.K.fx * q.x() / q.z() + view.K.cx, v = view.K.fy * q.y() / q.z() + view.K.cy;
      if (scan.times[i] <= frame && scan.times[i] + view.window >= frame && q.z() > 0 && u >= -0.5 && v >= -0.5 &&
          u < view.K.width - 0.5 && v < view.K.height - 0.5) {
        seen.push_back(p);
        moved.push_back(graph.deformPoint(p, graph.weightsFor(p, scan.times[i])));
      }
    }
    ASSERT_GT(seen.size(), 100u);
    auto rms = [&](const Eigen::Isometry3d& T_new) {
      double sum = 0;
      for (size_t k = 0; k < seen.size(); ++k) sum += (T_new.inverse() * moved[k] - T.inverse() * seen[k]).squaredNorm();
      return std::sqrt(sum / double(seen.size()));
    };
    Eigen::Matrix3Xd before(3, seen.size()), after(3, seen.size());
    for (size_t k = 0; k < seen.size(); ++k) before.col(Eigen::Index(k)) = seen[k], after.col(Eigen::Index(k)) = moved[k];
    const double best = rms(Eigen::Isometry3d(Eigen::umeyama(before, after, false)) * T);
    const Eigen::Isometry3d got = graph.deformPose(T, frame, view);
    EXPECT_LT(rms(got), 1.5 * best + 5e-4) << "frame " << frame << ": best rigid fit " << 1e3 * best << " mm";
    EXPECT_GT(rms(T), 2.0 * rms(got)) << "frame " << frame << ": the wall it saw moved";
  }
}

TEST(DeformationGraph, CameraPoseIgnoresSurfacesItDidNotTrackAgainst) {
  // The loop of OverlappingSurfacesFromDifferentTimesMoveIndependently seen by a camera 1 m in
  // front of the wall: at the end of the loop (time 1050) it was tracked against the late copy
  // only, which moves 2 cm; at the start (time 50) against the early one, which stays. A camera
  // that saw no node follows the nodes created nearest its time.
  std::vector<Eigen::Vector3f> pts;
  std::vector<uint32_t> times;
  appendFarScan(pts, times);
  appendWallTwice(pts, times, 0.05f, 0.0f, 0.1f);
  DeformationGraph graph = test::graphOf(pts, times);
  const Eigen::Vector3d shift(0.0, 0.0, 0.02);
  std::vector<DeformationConstraint> constraints;
  for (size_t i = 0; i < pts.size(); i += 5) {
    const Eigen::Vector3d p = pts[i].cast<double>();
    constraints.push_back({p, times[i], times[i] >= 1000 ? Eigen::Vector3d(p + shift) : p});
  }
  ASSERT_TRUE(graph.optimise(constraints).usable);
  const fusion::CameraView view{test::centredCamera(160, 120, 120), 3.0, 200};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << 0.5, 0.45, 0.0;  // looking at the loop's wall along +z
  const Eigen::Isometry3d end = graph.deformPose(T, 1050, view), start = graph.deformPose(T, 50, view);
  EXPECT_LT((end.translation() - (T.translation() + shift)).norm(), 1e-3);
  EXPECT_LT(angleDeg(end.linear() * T.linear().transpose()), 0.05);
  EXPECT_LT((start.translation() - T.translation()).norm(), 1e-3);
  EXPECT_LT(angleDeg(start.linear() * T.linear().transpose()), 0.05);
  Eigen::Isometry3d away = T;
  away.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_LT((graph.deformPose(away, 1050, view).translation() - (T.translation() + shift)).norm(), 2e-3)
      << "no node in view: the late nodes";
}

TEST(DeformationGraph, NodesDoNotDependOnInputOrder) {
  const BentPlank plank(0.0);
  std::vector<size_t> perm(plank.bent.size());
  std::iota(perm.begin(), perm.end(), size_t(0));
  std::shuffle(perm.begin(), perm.end(), std::mt19937(3));
  std::vector<Eigen::Vector3f> pts;
  std::vector<uint32_t> times;
  for (size_t i : perm) pts.push_back(plank.bent[i]), times.push_back(plank.times[i]);
  const DeformationGraph a = test::graphOf(plank.bent, plank.times), b = test::graphOf(pts, times);
  ASSERT_EQ(a.nodes().size(), b.nodes().size());
  for (size_t j = 0; j < a.nodes().size(); ++j) {
    EXPECT_EQ(a.nodes()[j].position, b.nodes()[j].position);
    EXPECT_EQ(a.nodes()[j].time, b.nodes()[j].time);
  }
}

TEST(DeformationGraph, RejectsTooFewOrUnsortedNodes) {
  EXPECT_THROW(test::graphOf({{0, 0, 0}, {1, 0, 0}}, {0, 1}), Error);
  std::vector<fusion::DeformationNode> nodes(8);
  for (size_t j = 0; j < nodes.size(); ++j) nodes[j].time = uint32_t(nodes.size() - j);
  EXPECT_THROW(DeformationGraph{nodes}, Error) << "the map is in creation order, so are its nodes";
}

using DeformationGpuTest = test::GpuTest;

TEST_F(DeformationGpuTest, GpuNodeWeightsAndDeformationMatchCpuReference) {
  const BentPlank plank(8.0);
  DeformationGraph graph = test::graphOf(plank.bent, plank.times);
  std::vector<DeformationConstraint> constraints;
  for (size_t i = 0; i < plank.bent.size(); i += 11)
    constraints.push_back({plank.bent[i].cast<double>(), plank.times[i], plank.straight[i].cast<double>()});
  ASSERT_TRUE(graph.optimise(constraints).usable);

  // Surfels in shuffled buffer order with random normals; the store's current buffer is the
  // spare one to check the deformer follows the store's buffer swap.
  fusion::SurfelStore store(ctx(), uint32_t(plank.bent.size()) + 10);
  store.current = 1;
  std::mt19937 rng(5);
  std::vector<size_t> order(plank.bent.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::shuffle(order.begin(), order.end(), rng);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::vector<fusion::layout::Surfel> raw(plank.bent.size());
  std::vector<Eigen::Vector3f> normals(raw.size());
  for (size_t i = 0; i < raw.size(); ++i) {
    const size_t k = order[i];
    raw[i] = {plank.bent[k].x(), plank.bent[k].y(), plank.bent[k].z(), 0x3c003c00u, 0, 0xffu, plank.times[k], 0};
    normals[i] = Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized();
  }
  // Normals packed as fusion_common.glsl does (octahedral, 2 x snorm16).
  auto encode = [](Eigen::Vector3f n) {
    n /= n.cwiseAbs().sum();
    Eigen::Vector2f e(n.x(), n.y());
    if (n.z() < 0) e = Eigen::Vector2f((1 - std::abs(n.y())) * (n.x() >= 0 ? 1 : -1), (1 - std::abs(n.x())) * (n.y() >= 0 ? 1 : -1));
    auto q = [](float v) { return uint32_t(uint16_t(int16_t(std::lround(std::clamp(v, -1.0f, 1.0f) * 32767.0f)))); };
    return q(e.x()) | (q(e.y()) << 16);
  };
  auto decode = [](uint32_t packed) {
    auto s = [](uint16_t v) { return std::max(float(int16_t(v)) / 32767.0f, -1.0f); };
    Eigen::Vector2f e(s(uint16_t(packed & 0xffff)), s(uint16_t(packed >> 16)));
    Eigen::Vector3f n(e.x(), e.y(), 1 - std::abs(e.x()) - std::abs(e.y()));
    if (n.z() < 0) n.head<2>() = Eigen::Vector2f((1 - std::abs(e.y())) * (e.x() >= 0 ? 1 : -1), (1 - std::abs(e.x())) * (e.y() >= 0 ? 1 : -1));
    return n.normalized();
  };
  for (size_t i = 0; i < raw.size(); ++i) raw[i].normal = encode(normals[i]);
  store.buffers[store.current].uploadBytes(raw.data(), raw.size() * sizeof(raw[0]));
  store.count = uint32_t(raw.size());
  fusion::SurfelDeformer deformer(ctx());

  // The nodes and weights: the same nodes unless two candidates are equally far (float vs
  // double), then the same weights.
  const std::vector<fusion::NodeWeights> gpu_weights = deformer.weights(store, graph);
  ASSERT_EQ(gpu_weights.size(), raw.size());
  std::vector<fusion::NodeWeights> cpu_weights(raw.size());
  size_t same_nodes = 0;
  double max_weight = 0;
  for (size_t i = 0; i < raw.size(); ++i) {
    const Eigen::Vector3d p(raw[i].x, raw[i].y, raw[i].z);
    cpu_weights[i] = graph.weightsFor(p, raw[i].init_time);
    if (gpu_weights[i].node == cpu_weights[i].node) {
      ++same_nodes;
      for (int j = 0; j < fusion::kNodesPerPoint; ++j)
        max_weight = std::max(max_weight, double(std::abs(gpu_weights[i].weight[size_t(j)] - cpu_weights[i].weight[size_t(j)])));
      continue;
    }
    // A different choice: the distances of the differing nodes tie within float precision.
    for (int j = 0; j <= fusion::kNodesPerPoint - 1; ++j) {
      const double dg = (graph.nodes()[gpu_weights[i].node[size_t(j)]].position - p).norm();
      const double dc = (graph.nodes()[cpu_weights[i].node[size_t(j)]].position - p).norm();
      ASSERT_NEAR(dg, dc, 1e-6) << "surfel " << i << " node " << j;
    }
  }
  EXPECT_GT(same_nodes, raw.size() * 99 / 100);
  EXPECT_LT(max_weight, 1e-5);

  deformer.apply(store, graph);
  const auto out = test::downloadSurfels(store);
  ASSERT_EQ(out.size(), raw.size());
  double max_pos = 0, max_normal = 0, max_moved = 0;
  for (size_t i = 0; i < raw.size(); ++i) {
    const Eigen::Vector3d p(raw[i].x, raw[i].y, raw[i].z);
    const Eigen::Vector3d want = graph.deformPoint(p, cpu_weights[i]);
    const Eigen::Vector3d want_n = graph.deformNormal(decode(raw[i].normal).cast<double>(), cpu_weights[i]);
    max_pos = std::max(max_pos, (Eigen::Vector3d(out[i].x, out[i].y, out[i].z) - want).norm());
    max_normal = std::max(max_normal, (decode(out[i].normal).cast<double>() - want_n).norm());
    max_moved = std::max(max_moved, (want - p).norm());
    EXPECT_EQ(out[i].init_time, raw[i].init_time);
    EXPECT_EQ(out[i].conf_radius, raw[i].conf_radius);
  }
  EXPECT_GT(max_moved, 0.1) << "the deformation is not trivial";
  EXPECT_LT(max_pos, 1e-5) << "float GPU vs double CPU";
  EXPECT_LT(max_normal, 1e-3) << "octahedral 16-bit encoding";
}

Frame patternFrame(int w, int h, double phase) {
  Frame f;
  f.depth = ImageF32(w, h);
  f.color = ImageRgb8(w, h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const double s = std::sin(0.05 * u + phase) * std::cos(0.07 * v - 2 * phase);
      f.depth.at(u, v) = float(1.5 + 0.8 * s);
      for (int c = 0; c < 3; ++c) f.color.at(u, v, c) = uint8_t(127 + 120 * std::sin(0.03 * (u + 2 * v) * (c + 1) + 3 * phase));
    }
  return f;
}

TEST(Ferns, SameViewMatchesDifferentViewDoesNot) {
  fusion::FernDatabase db;
  const Frame a = patternFrame(160, 120, 0.0), b = patternFrame(160, 120, 1.3);
  const auto ca = db.encode(a), cb = db.encode(b);
  ASSERT_EQ(ca.size(), 500u);
  Eigen::Isometry3d Ta = Eigen::Isometry3d::Identity();
  Ta.translation() << 1, 2, 3;
  EXPECT_TRUE(db.addIfNovel(ca, Ta, 10));
  EXPECT_FALSE(db.addIfNovel(ca, Ta, 11)) << "a repeated view is not a new keyframe";
  const auto m = db.bestMatch(ca, 100);
  EXPECT_EQ(m.keyframe, 0);
  EXPECT_EQ(m.dissimilarity, 0.0f);
  EXPECT_EQ(db.bestMatch(ca, 9).keyframe, -1) << "keyframes after max_time are not candidates";
  EXPECT_GT(db.bestMatch(cb, 100).dissimilarity, 0.3095f);
  EXPECT_TRUE(db.addIfNovel(cb, Eigen::Isometry3d::Identity(), 12));
  EXPECT_EQ(db.bestMatch(cb, 100).keyframe, 1);
  EXPECT_EQ(db.keyframes().size(), 2u);
  EXPECT_EQ(db.encode(patternFrame(40, 30, 0.0)).size(), 500u) << "smaller than 80x60 works too";
  EXPECT_THROW(db.bestMatch(std::vector<uint8_t>(3, 0), 100), Error);
}

}  // namespace
}  // namespace vklabel
