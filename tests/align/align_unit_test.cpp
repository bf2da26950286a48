// Unit tests of the alignment library on small synthetic inputs with known answers: KD-tree
// against brute force, landmarks (and their errors), crop,
// ICP (every kernel, with outliers), table plane, rotation sets, visibility, colour agreement,
// the mesh-to-points frame finder and the scene's objects file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <random>

#include "core/align/cloud.h"
#include "core/align/crop.h"
#include "core/align/icp.h"
#include "core/align/landmarks.h"
#include "core/align/mesh_to_points.h"
#include "core/align/model.h"
#include "core/align/point_index.h"
#include "core/align/quality.h"
#include "core/align/rotations.h"
#include "core/align/scene_objects.h"
#include "core/align/table.h"
#include "core/mesh/sampling.h"
#include "core/scene/scene.h"
#include "core/types/error.h"
#include "tests/align/align_unit_util.h"
#include "tests/support/raycast.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;
using test::angleDeg;
using test::expectError;
using test::pose;

// Scene points on the surface of `model` posed by T (samples of a second seed) plus noise.
std::vector<Eigen::Vector3f> surfacePoints(const Mesh& mesh, const Eigen::Isometry3d& T, double spacing, double noise,
                                           uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, float(noise));
  std::vector<Eigen::Vector3f> out;
  for (const SurfacePoint& s : mesh::sampleSurface(mesh, spacing, seed))
    out.push_back(T.cast<float>() * s.position + Eigen::Vector3f(g(rng), g(rng), g(rng)));
  return out;
}

TEST(PointIndex, AgreesWithBruteForce) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<Eigen::Vector3f> pts(3000);
  for (auto& p : pts) p = Eigen::Vector3f(u(rng), u(rng), u(rng));
  const align::PointIndex index(pts);
  std::vector<uint32_t> found, knn;
  for (int q = 0; q < 200; ++q) {
    const Eigen::Vector3f x(u(rng), u(rng), u(rng));
    int64_t best = -1;
    float best_d2 = 1e9f;
    std::vector<uint32_t> within;
    for (size_t i = 0; i < pts.size(); ++i) {
      const float d2 = (pts[i] - x).squaredNorm();
      if (d2 < best_d2) best_d2 = d2, best = int64_t(i);
      if (d2 < 0.15f * 0.15f) within.push_back(uint32_t(i));
    }
    float d2 = 0;
    EXPECT_EQ(index.nearest(x, 10.0f, &d2), best);
    EXPECT_FLOAT_EQ(d2, best_d2);
    EXPECT_EQ(index.nearest(x, std::sqrt(best_d2) * 0.99f), -1) << "the bound excludes the nearest point";
    index.withinRadius(x, 0.15f, &found);
    std::sort(found.begin(), found.end());
    EXPECT_EQ(found, within);
    index.nearestK(x, 5, &knn);
    ASSERT_EQ(knn.size(), 5u);
    EXPECT_EQ(int64_t(knn.front()), best);
  }
  EXPECT_EQ(align::PointIndex().nearest(Eigen::Vector3f::Zero(), 1.0f), -1);
}

TEST(Landmarks, ExactFitAndClearErrors) {
  const Eigen::Isometry3d T = pose(0.3, -0.1, 0.8, 1.2, {1, 2, 3});
  const std::vector<Eigen::Vector3d> model = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.05, 0.02}, {0.03, 0.02, 0.08}};
  std::vector<Eigen::Vector3d> scene;
  for (const auto& m : model) scene.push_back(T * m);
  const align::LandmarkFit fit = align::fitLandmarks(scene, model);
  EXPECT_TRUE(fit.T_world_object.isApprox(T, 1e-9));
  EXPECT_LT(fit.rms_m, 1e-12);
  const std::vector<Eigen::Vector3d> three(model.begin(), model.begin() + 3), scene3(scene.begin(), scene.begin() + 3);
  EXPECT_TRUE(align::fitLandmarks(scene3, three).T_world_object.isApprox(T, 1e-9)) << "three points suffice";

  expectError([&] { align::fitLandmarks(scene, three); }, "4 scene points but 3 model points");
  expectError([&] { align::fitLandmarks({scene[0], scene[1]}, {model[0], model[1]}); }, "at least 3 point pairs");
  std::vector<Eigen::Vector3d> same = scene3;
  same[2] = same[0] + Eigen::Vector3d(0.0005, 0, 0);
  expectError([&] { align::fitLandmarks(same, three); }, "scene points 1 and 3 coincide");
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {0.05, 0.05, 0}, {0.1, 0.1001, 0}};
  expectError([&] { align::fitLandmarks(scene3, line); }, "model points are collinear");
}

TEST(Crop, UsesTheSurfaceNotTheVertices) {
  // A 30 cm box has vertices only at its corners: a vertex crop would keep nothing near a face centre.
  const Mesh box = test::makeBox({0.3f, 0.3f, 0.3f});
  const align::ModelCloud model = align::makeModelCloud(box);
  const Eigen::Isometry3d T = pose(1, 2, 0.5, 0.3, {0, 0, 1});
  const std::vector<Eigen::Vector3f> pts = {(T * Eigen::Vector3d(0, 0, 0.155)).cast<float>(),  // 5 mm off a face centre
                                            (T * Eigen::Vector3d(0, 0, 0.17)).cast<float>(),   // 2 cm off
                                            (T * Eigen::Vector3d(0.1, 0.05, 0.0)).cast<float>(),  // inside, 5 cm deep
                                            (T * Eigen::Vector3d(0.149, 0.1, -0.1)).cast<float>()};
  EXPECT_EQ(align::cropNearModel(pts, model, T), (std::vector<uint32_t>{0, 3}));
  EXPECT_EQ(align::cropNearModel(pts, model, T, {.distance_m = 0.03}), (std::vector<uint32_t>{0, 1, 3}));
  // Largest cluster: two groups 10 cm apart.
  std::vector<Eigen::Vector3f> two;
  for (int i = 0; i < 20; ++i) two.emplace_back(0.005f * i, 0, 0);
  for (int i = 0; i < 5; ++i) two.emplace_back(0.3f + 0.005f * i, 0, 0);
  std::vector<uint32_t> all(two.size());
  std::iota(all.begin(), all.end(), 0u);
  const auto big = align::largestCluster(two, all, 0.01);
  EXPECT_EQ(big.size(), 20u);
  EXPECT_EQ(big.front(), 0u);
}

TEST(Icp, RecoversAKnownPoseWithEveryKernel) {
  const Mesh mesh = test::makeBox({0.12f, 0.08f, 0.05f});
  const align::ModelCloud model = align::makeModelCloud(mesh);
  const Eigen::Isometry3d T = pose(0.4, -0.3, 0.9, 0.8, {0.3, -1, 0.2});
  const std::vector<Eigen::Vector3f> scene = surfacePoints(mesh, T, 0.002, 0.001, 3);
  const Eigen::Isometry3d start = T * pose(0.006, -0.004, 0.005, 6.0 * M_PI / 180, {1, 1, 0});
  for (auto kernel : {align::RobustKernel::None, align::RobustKernel::Huber, align::RobustKernel::Tukey}) {
    align::IcpOptions o;
    o.kernel = kernel;
    const align::IcpResult r = align::icp(scene, model, start, o);
    EXPECT_LT((r.T_world_object.translation() - T.translation()).norm(), 0.0003) << int(kernel);
    EXPECT_LT(angleDeg(r.T_world_object, T), 0.1) << int(kernel);
    EXPECT_TRUE(r.converged) << int(kernel);
    EXPECT_NEAR(r.rmse_m, 0.001, 0.0003) << "point-to-plane RMS of the noise";
  }
  // Noise-free: exact.
  const align::IcpResult exact = align::icp(surfacePoints(mesh, T, 0.002, 0.0, 4), model, start);
  EXPECT_LT((exact.T_world_object.translation() - T.translation()).norm(), 2e-5);
  EXPECT_LT(angleDeg(exact.T_world_object, T), 0.02);
  expectError([&] { align::icp({Eigen::Vector3f::Zero()}, model, start); }, "at least 6 scene points");
}

// A printed flat face seen away from its edges: the depth leaves the slide along it free, the print
// (coloured ICP, with a different gain and offset than the model's colours) pins it.
TEST(Icp, ColourPinsTheSlideAlongAFlatFace) {
  const auto print = [](float x, float y) {
    return 0.5f + 0.35f * std::sin(2.0f * float(M_PI) * x / 0.03f) * std::cos(2.0f * float(M_PI) * y / 0.025f);
  };
  Mesh mesh;  // 8 x 8 cm in z = 0, 1 mm grid, vertex colours
  const int n = 81;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const float x = -0.04f + 0.001f * float(i), y = -0.04f + 0.001f * float(j);
      mesh.positions.emplace_back(x, y, 0.0f);
      mesh.colors.push_back(Eigen::Vector3f::Constant(print(x, y)));
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      mesh.triangles.emplace_back(a, a + 1, a + n + 1);
      mesh.triangles.emplace_back(a, a + n + 1, a + n);
    }
  const align::ModelCloud model = align::makeModelCloud(mesh);
  ASSERT_EQ(model.luminance_gradients.size(), model.samples.size());
  const Eigen::Isometry3d T = pose(0.1, -0.2, 0.8, 0.6, {0.2, 1, -0.4});
  std::mt19937 rng(8);
  std::normal_distribution<float> noise(0.0f, 0.001f);
  std::vector<Eigen::Vector3f> points, colors;
  for (const SurfacePoint& s : mesh::sampleSurface(mesh, 0.0015, 9)) {
    if (s.position.head<2>().cwiseAbs().maxCoeff() > 0.025f) continue;  // 1.5 cm from every edge
    points.push_back(T.cast<float>() * s.position + noise(rng) * (T.linear().cast<float>() * Eigen::Vector3f::UnitZ()));
    colors.push_back(Eigen::Vector3f::Constant(0.8f * print(s.position.x(), s.position.y()) + 0.05f));
  }
  const Eigen::Isometry3d start = T * pose(0.005, -0.003, 0.0, 0.0, {0, 0, 1});
  align::IcpOptions geometry;
  geometry.color_weight_m = 0.0;
  const double slid = (align::icp(points, colors, model, start, geometry).T_world_object.translation() -
                       T.translation()).norm();
  const align::IcpResult coloured = align::icp(points, colors, model, start);
  const double pinned = (coloured.T_world_object.translation() - T.translation()).norm();
  std::printf("flat printed face started 5.8 mm off along it: geometry only %.2f mm, coloured ICP %.2f mm off\n",
              slid * 1000, pinned * 1000);
  EXPECT_GT(slid, 0.004) << "the slide should be free for the depth (else this tests nothing)";
  EXPECT_LT(pinned, 0.0005);
  EXPECT_LT(angleDeg(coloured.T_world_object, T), 0.5);
  // Without scene colours the term is off: the same result as geometry only.
  EXPECT_NEAR((align::icp(points, model, start).T_world_object.translation() - T.translation()).norm(), slid, 1e-9);
}

TEST(Icp, TukeyIgnoresOutliersThatPullLeastSquares) {
  const Mesh mesh = test::makeBox({0.12f, 0.08f, 0.05f});
  const align::ModelCloud model = align::makeModelCloud(mesh);
  const Eigen::Isometry3d T = pose(0, 0, 1, 0.5, {0, 0, 1});
  std::vector<Eigen::Vector3f> scene = surfacePoints(mesh, T, 0.003, 0.0005, 5);
  // A slab of clutter 1 cm above the top face (e.g. a lid lying on the box), 30 % of the points.
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-0.06f, 0.06f);
  const size_t n = scene.size();
  for (size_t i = 0; i < n * 3 / 10; ++i)
    scene.push_back((T.cast<float>() * Eigen::Vector3f(u(rng), u(rng) * 0.6f, 0.025f + 0.012f)));
  // One level whose distance takes in the clutter; Tukey's c = 1 cm gives the clutter no weight.
  align::IcpOptions o;
  o.max_distances_m = {0.02};
  o.kernel_fraction = 0.5;
  const align::IcpResult robust = align::icp(scene, model, T, o);
  o.kernel = align::RobustKernel::None;
  const align::IcpResult plain = align::icp(scene, model, T, o);
  const double e_robust = (robust.T_world_object.translation() - T.translation()).norm();
  const double e_plain = (plain.T_world_object.translation() - T.translation()).norm();
  EXPECT_LT(e_robust, 0.0005);
  EXPECT_GT(e_plain, 2 * e_robust) << "least squares is dragged towards the clutter";
}

TEST(TablePlane, FitsTheClickedPlaneNotTheObjects) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  std::normal_distribution<float> g(0.0f, 0.002f);
  const Eigen::Isometry3d T_wt = pose(0.2, 0.1, -0.7, 0.3, {1, 0.5, 0});
  align::SceneCloud c;
  for (int i = 0; i < 20000; ++i) {
    c.positions.push_back((T_wt * Eigen::Vector3d(u(rng), u(rng), g(rng))).cast<float>());
    c.normals.push_back(T_wt.linear().col(2).cast<float>());
  }
  for (int i = 0; i < 2500; ++i) {  // a box standing on the table near the click (30 % of the points there)
    c.positions.push_back(
        (T_wt * Eigen::Vector3d(0.05 + 0.1 * u(rng), 0.1 * u(rng), 0.1 + 0.2 * u(rng))).cast<float>());
    c.normals.push_back(T_wt.linear().col(0).cast<float>());
  }
  c.viewpoints = {T_wt * Eigen::Vector3d(0.5, 0, 0.6), T_wt * Eigen::Vector3d(-0.4, 0.3, 0.5)};
  const Eigen::Vector3d click = T_wt * Eigen::Vector3d(0.1, 0.0, 0.0);
  const align::TablePlane t = align::fitTablePlane(c, click);
  EXPECT_LT(std::acos(std::min(1.0, t.normal.dot(T_wt.linear().col(2)))) * 180 / M_PI, 0.2);
  EXPECT_NEAR(t.distance(T_wt.translation()), 0.0, 0.0005);
  EXPECT_NEAR(t.T_world_table.translation().z(), (T_wt * Eigen::Vector3d(0.1, 0, 0)).z(), 0.001);
  EXPECT_NEAR(t.T_world_table.linear().determinant(), 1.0, 1e-9);
  // Seen from below, the normal flips; without viewpoints the point normals decide.
  align::SceneCloud below = c;
  below.viewpoints = {T_wt * Eigen::Vector3d(0, 0, -1)};
  EXPECT_LT(align::fitTablePlane(below, click).normal.dot(T_wt.linear().col(2)), -0.99);
  below.viewpoints.clear();
  EXPECT_GT(align::fitTablePlane(below, click).normal.dot(T_wt.linear().col(2)), 0.99);
  // Above-table segmentation keeps the box.
  EXPECT_NEAR(double(align::aboveTable(c.positions, t.T_world_table).size()), 2500 * 0.975, 150);
  expectError([&] { align::fitTablePlane(c, Eigen::Vector3d(5, 5, 5)); }, "click on the table");
}

TEST(Rotations, UniformGridAndAxisGroup) {
  const auto grid = align::uniformRotations(200);
  ASSERT_EQ(grid.size(), 200u);
  // Covering: a random rotation is never far from the grid. Equal balls around 200 rotations
  // would have a radius of 26 degrees ((t - sin t) / pi = 1/200).
  // Random rotations do worse: the reference for "spread evenly".
  std::mt19937 rng(8);
  std::normal_distribution<double> g;
  const auto random = [&] {
    return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
  };
  std::vector<Eigen::Matrix3d> iid;
  for (int k = 0; k < 200; ++k) iid.push_back(random());
  const auto covering = [&](const std::vector<Eigen::Matrix3d>& set, double& mean) {
    double worst = 0;
    mean = 0;
    std::mt19937 probe_rng(9);
    std::normal_distribution<double> pg;
    for (int k = 0; k < 500; ++k) {
      const Eigen::Matrix3d R = Eigen::Quaterniond(pg(probe_rng), pg(probe_rng), pg(probe_rng), pg(probe_rng))
                                    .normalized()
                                    .toRotationMatrix();
      double best = 10;
      for (const auto& G : set) best = std::min(best, Eigen::AngleAxisd(G.transpose() * R).angle());
      worst = std::max(worst, best), mean += best / 500;
    }
    return worst * 180 / M_PI;
  };
  double mean_grid, mean_iid;
  const double worst_grid = covering(grid, mean_grid), worst_iid = covering(iid, mean_iid);
  std::printf("200 rotations: nearest grid rotation %.1f degrees on average, %.1f at worst (random set: %.1f, %.1f)\n",
              mean_grid * 180 / M_PI, worst_grid, mean_iid * 180 / M_PI, worst_iid);
  EXPECT_LT(worst_grid, 38.0);
  EXPECT_LT(worst_grid, worst_iid);
  EXPECT_LT(mean_grid, mean_iid);
  const auto axes = align::axisRotations();
  ASSERT_EQ(axes.size(), 24u);
  for (size_t i = 0; i < axes.size(); ++i) {
    EXPECT_NEAR(axes[i].determinant(), 1.0, 1e-12);
    for (size_t j = 0; j < i; ++j) EXPECT_FALSE(axes[i].isApprox(axes[j]));
  }
}

TEST(Model, SurfaceDistanceSeesSymmetries) {
  const align::ModelCloud box = align::makeModelCloud(test::makeBox({0.1f, 0.06f, 0.04f}));
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const auto half = align::surfaceDistance(box, I, pose(0, 0, 0, M_PI, {0, 0, 1}));
  EXPECT_LT(half.p99_m, 0.003) << "a half turn maps a box onto itself (up to the sample spacing)";
  const auto quarter = align::surfaceDistance(box, I, pose(0, 0, 0, M_PI / 2, {0, 0, 1}));
  EXPECT_GT(quarter.p99_m, 0.015);
  EXPECT_GT(quarter.mean_m, 0.004);
}

TEST(Model, SymmetricAddCountsOnlyDeclaredSymmetries) {
  align::ModelCloud box = align::makeModelCloud(test::makeBox({0.1f, 0.06f, 0.04f}));
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity(), half = pose(0, 0, 0, M_PI, {0, 0, 1});
  // Undeclared, the half-turned twin is another answer however alike the shapes.
  EXPECT_GT(align::symmetricAdd(box, I, half), 0.02);
  box.symmetries.discrete.push_back(half);
  EXPECT_LT(align::symmetricAdd(box, I, half), 1e-9);
  EXPECT_GT(align::symmetricAdd(box, I, pose(0, 0, 0, M_PI / 2, {0, 0, 1})), 0.01);
  // A continuous symmetry about z through the origin: any turn about it is one answer, a shift is not.
  box.symmetries = {};
  box.symmetries.continuous.push_back({});
  EXPECT_LT(align::symmetricAdd(box, I, pose(0, 0, 0, 1.0, {0, 0, 1})), 0.0005);
  EXPECT_NEAR(align::symmetricAdd(box, I, pose(0, 0, 0.004, 0, {0, 0, 1})), 0.004, 1e-6);
}

TEST(Visibility, ExpectsOnlyWhatTheCameraCouldSee) {
  const Mesh mesh = test::makeBox({0.1f, 0.1f, 0.1f});
  const align::ModelCloud model = align::makeModelCloud(mesh, 0.003);
  const Eigen::Isometry3d T = pose(0, 0, 1, 0, {0, 0, 1});
  // The camera at the origin sees the face at z = 0.95; the scene has data behind the box (a wall).
  align::AlignTarget target;
  target.viewpoints = {Eigen::Vector3d::Zero()};
  for (float x = -0.3f; x <= 0.3f; x += 0.004f)
    for (float y = -0.3f; y <= 0.3f; y += 0.004f) target.all_points.emplace_back(x, y, 1.5f);
  const align::SceneVisibility vis(target, T * model.centroid, model.radius);
  const auto expected = vis.expectedSamples(model, T);
  ASSERT_FALSE(expected.empty());
  for (uint32_t i : expected) EXPECT_NEAR(model.samples[i].position.z(), -0.05f, 1e-4) << "only the front face";
  // An occluder 10 cm in front hides the left half of that face.
  for (float x = -0.3f; x <= 0.0f; x += 0.003f)
    for (float y = -0.3f; y <= 0.3f; y += 0.003f) target.all_points.emplace_back(x, y, 0.85f);
  const auto partly = align::SceneVisibility(target, T * model.centroid, model.radius).expectedSamples(model, T);
  EXPECT_NEAR(double(partly.size()), expected.size() / 2.0, expected.size() * 0.1);
  // The fit quality against a scene that holds just the front face: overlap about 1.
  std::vector<Eigen::Vector3f> front;
  for (uint32_t i : expected) front.push_back(T.cast<float>() * model.samples[i].position);
  const align::FitQuality q = align::evaluateFit(front, model, T, vis);
  EXPECT_GT(q.overlap, 0.95);
  EXPECT_DOUBLE_EQ(q.inlier_fraction, 1.0);
  EXPECT_TRUE(q.passed);
}

TEST(Color, AgreementTellsApartPosesGeometryCannot) {
  // A box coloured along x (vertex colours); a half turn about z looks the same but reverses them.
  Mesh mesh = test::makeBox({0.12f, 0.06f, 0.06f});
  for (const auto& p : mesh.positions) mesh.colors.push_back(Eigen::Vector3f::Constant(p.x() > 0 ? 0.9f : 0.1f));
  const align::ModelCloud model = align::makeModelCloud(mesh);
  ASSERT_EQ(model.colors.size(), model.samples.size());
  const Eigen::Isometry3d T = pose(0, 0, 0.5, 0.2, {0, 1, 0});
  std::vector<Eigen::Vector3f> pts, cols;
  for (size_t i = 0; i < model.samples.size(); i += 3) {
    pts.push_back(T.cast<float>() * model.samples[i].position);
    cols.push_back(model.colors[i] * 0.7f + Eigen::Vector3f::Constant(0.1f));  // other lighting
  }
  const auto right = align::colorAgreement(pts, cols, model, T, 0.003);
  const auto flipped = align::colorAgreement(pts, cols, model, T * pose(0, 0, 0, M_PI, {0, 0, 1}), 0.003);
  ASSERT_TRUE(right && flipped);
  EXPECT_GT(*right, 0.95);
  EXPECT_LT(*flipped, 0.0);
  EXPECT_FALSE(align::colorAgreement(pts, {}, model, T, 0.003)) << "no scene colours";
}

TEST(MeshToPoints, FindsTheFixedTransformBetweenFrames) {
  // An asymmetric object: a box with a smaller box on one corner, as one mesh.
  Mesh mesh = test::makeBox({0.1f, 0.06f, 0.04f});
  Mesh knob = test::makeBox({0.03f, 0.02f, 0.02f});
  const int base = int(mesh.positions.size());
  for (const auto& p : knob.positions) mesh.positions.push_back(p + Eigen::Vector3f(0.035f, 0.02f, 0.03f));
  for (const auto& t : knob.triangles) mesh.triangles.push_back(t + Eigen::Vector3i::Constant(base));
  // The other frame: axes permuted and re-centred, points sampled from the surface.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  T = pose(0.01, -0.02, 0.005, 0.05, {1, 1, 1}) * T;
  std::vector<Eigen::Vector3d> pts;
  for (const SurfacePoint& s : mesh::sampleSurface(mesh, 0.004, 77)) pts.push_back(T * s.position.cast<double>());
  const align::MeshToPointsFit fit = align::alignMeshToPoints(mesh, pts);
  EXPECT_LT((fit.T_points_mesh.translation() - T.translation()).norm(), 0.0005);
  EXPECT_LT(angleDeg(fit.T_points_mesh, T), 0.3);
  EXPECT_GT(fit.inlier_fraction, 0.99);
  expectError([&] { align::alignMeshToPoints(mesh, {pts.begin(), pts.begin() + 5}); }, "at least 10 points");
}

TEST(SceneObjects, AddsWithNewIdsKeepsOthersAndRemoves) {
  const fs::path dir = test::freshOutputDir("align-scene-objects");
  scene::Scene s;
  s.folder = dir.string();
  s.files.log = "log";
  scene::saveScene(s);
  s = scene::loadScene(dir.string());
  ObjectClass mug{.name = "025_mug", .mesh_path = (dir / "mug.obj").string(), .label = 14};
  align::FitQuality q;
  q.rmse_m = 0.001, q.inlier_fraction = 0.95, q.overlap = 0.9, q.passed = true;
  const auto a = align::addAlignedObject(s, mug, pose(0.1, 0, 0, 0, {0, 0, 1}), q, "3-point");
  const auto b = align::addAlignedObject(s, mug, pose(0.3, 0, 0, 0, {0, 0, 1}), q, "1-click");
  EXPECT_EQ(a.instance_id, 1);
  EXPECT_EQ(b.instance_id, 2) << "a second instance of the same mesh";
  auto objects = scene::loadObjects(s.path(s.files.objects));
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(objects[1].class_id, 14);
  EXPECT_EQ(objects[1].fit->method, "1-click");
  EXPECT_NEAR(objects[1].fit->overlap, 0.9, 1e-9);
  align::removeAlignedObject(s, 1);
  objects = scene::loadObjects(s.path(s.files.objects));
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].instance_id, 2);
  EXPECT_EQ(align::addAlignedObject(s, mug, pose(0, 0, 0, 0, {0, 0, 1}), q, "3-point").instance_id, 1)
      << "the smallest free id";
  expectError([&] { align::removeAlignedObject(s, 7); }, "no instance 7 (present: 2, 1)");
  align::saveTableFrame(s, pose(0, 0, 0.7, 0.1, {1, 0, 0}));
  EXPECT_TRUE(scene::loadScene(dir.string()).T_world_table->isApprox(pose(0, 0, 0.7, 0.1, {1, 0, 0}), 1e-9));
}

}  // namespace
}  // namespace vklabel
