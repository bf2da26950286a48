// The colour fit's pieces: the CPU silhouette against an independent reference (a convex mesh
// covers a pixel centre exactly when the centre lies in the convex hull of its projected
// corners), the simplified silhouette mesh against the full one, and the fit on synthetic views
// whose colours follow the true outline.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/align/color_fit.h"
#include "core/align/silhouette.h"
#include "core/mesh/mesh_io.h"
#include "core/synth/synth.h"
#include "core/types/error.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

// A camera at `eye` looking at `target`, y down as the image (x right, z forward).
Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << x, z.cross(x), z;
  T.translation() = eye;
  return T;
}

// Pixels of `box` whose centre lies in the convex hull of `corners` (window coordinates), by
// the hull's edges (Andrew's monotone chain); the distance to the nearest hull edge in `margin`.
std::vector<uint8_t> insideHull(std::vector<Eigen::Vector2d> corners, const align::PixelBox& box,
                                std::vector<double>& margin) {
  std::sort(corners.begin(), corners.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull;
  for (int pass = 0; pass < 2; ++pass) {
    const size_t start = hull.size();
    for (const Eigen::Vector2d& p : corners) {
      while (hull.size() >= start + 2 && cross(hull[hull.size() - 2], hull.back(), p) <= 0) hull.pop_back();
      hull.push_back(p);
    }
    hull.pop_back();
    std::reverse(corners.begin(), corners.end());
  }
  std::vector<uint8_t> in(box.pixels(), 0);
  margin.assign(box.pixels(), 1e9);
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x) {
      const Eigen::Vector2d p(x, y);
      bool inside = true;
      for (size_t k = 0; k < hull.size(); ++k) {
        const Eigen::Vector2d a = hull[k], b = hull[(k + 1) % hull.size()];
        const double signed_distance = cross(a, b, p) / (b - a).norm();
        inside = inside && signed_distance >= 0;
        margin[size_t(y) * size_t(box.width) + size_t(x)] =
            std::min(margin[size_t(y) * size_t(box.width) + size_t(x)], std::abs(signed_distance));
      }
      in[size_t(y) * size_t(box.width) + size_t(x)] = inside;
    }
  return in;
}

std::vector<uint8_t> silhouetteMask(const align::SilhouetteMesh& mesh, const Eigen::Isometry3d& T_camera_object,
                                    const Intrinsics& K, const align::PixelBox& box) {
  align::SilhouetteBuffers buffers;
  std::vector<uint8_t> mask(box.pixels(), 0);
  for (uint32_t i : align::rasterSilhouette(mesh, T_camera_object.cast<float>(), K, box, buffers)) {
    EXPECT_EQ(mask[i], 0) << "pixel " << i << " reported twice";
    mask[i] = 1;
  }
  return mask;
}

TEST(Silhouette, BoxCoversExactlyTheHullOfItsCorners) {
  const Mesh box = synth::makeBox({0.12f, 0.07f, 0.04f});
  const align::SilhouetteMesh mesh = align::makeSilhouetteMesh(box);
  ASSERT_EQ(mesh.triangles.size(), 12u);
  const Intrinsics K{640, 480, 525.0, 525.0, 319.5, 239.5};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), offset(-0.1, 0.1);
  size_t covered = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d T_camera_object =
        Eigen::Translation3d(offset(rng), offset(rng), 0.6 + offset(rng)) *
        Eigen::AngleAxisd(angle(rng), Eigen::Vector3d(offset(rng), offset(rng), 0.1).normalized());
    const align::PixelBox b = align::projectedBox(mesh, T_camera_object, K, 3);
    ASSERT_GT(b.pixels(), 0u);
    std::vector<Eigen::Vector2d> corners;
    for (const Eigen::Vector3f& p_object : mesh.positions) {
      const Eigen::Vector3d p = T_camera_object * p_object.cast<double>();
      corners.emplace_back(K.fx * p.x() / p.z() + K.cx - b.u0, K.fy * p.y() / p.z() + K.cy - b.v0);
    }
    std::vector<double> margin;
    const std::vector<uint8_t> expected = insideHull(corners, b, margin);
    const std::vector<uint8_t> got = silhouetteMask(mesh, T_camera_object, K, b);
    for (size_t i = 0; i < b.pixels(); ++i) {
      if (margin[i] < 1e-3) continue;  // on an edge: either answer is right
      ASSERT_EQ(got[i], expected[i]) << "trial " << trial << ", window pixel " << i % size_t(b.width) << ","
                                     << i / size_t(b.width);
      covered += got[i];
    }
    // The window holds the whole outline, with the margin on each side clear.
    for (int x = 0; x < b.width; ++x) EXPECT_EQ(got[size_t(x)], 0) << "top row";
  }
  EXPECT_GT(covered, 20000u);
}

TEST(Silhouette, SimplifiedMeshKeepsTheOutline) {
  VKLABEL_REQUIRE_DATA(models, "ycb-models");
  const Mesh full = mesh::loadMesh((models / "037_scissors" / "textured.obj").string());
  const align::SilhouetteMesh simplified = align::makeSilhouetteMesh(full);
  const align::SilhouetteMesh welded = align::makeSilhouetteMesh(full, full.triangles.size());
  EXPECT_LE(simplified.triangles.size(), 4000u);
  EXPECT_LT(simplified.triangles.size(), welded.triangles.size() / 2);
  const Intrinsics K{640, 480, 525.0, 525.0, 319.5, 239.5};
  for (const Eigen::Vector3d& eye : {Eigen::Vector3d(0.5, 0.1, 0.5), Eigen::Vector3d(-0.3, -0.5, 0.6)}) {
    const Eigen::Isometry3d T_camera_object = lookAt(eye, Eigen::Vector3d::Zero()).inverse();
    const align::PixelBox b = align::projectedBox(welded, T_camera_object, K, 2);
    const std::vector<uint8_t> a = silhouetteMask(welded, T_camera_object, K, b);
    const std::vector<uint8_t> s = silhouetteMask(simplified, T_camera_object, K, b);
    size_t area = 0, differ = 0;
    for (size_t i = 0; i < b.pixels(); ++i) area += a[i], differ += a[i] != s[i];
    EXPECT_GT(area, 1000u);
    EXPECT_LT(double(differ), 0.01 * double(area)) << "of " << area << " pixels";
  }
}

// Six views round a box at T_true whose pixels are coloured by the true outline (two object
// colours, two background colours, `noise` of the pixels of the other region's colours).
std::vector<align::ColorView> outlineViews(const align::SilhouetteMesh& mesh, const Eigen::Isometry3d& T_true,
                                           double noise, uint32_t seed) {
  const Intrinsics K{640, 480, 525.0, 525.0, 319.5, 239.5};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const uint8_t object_colors[2][3] = {{200, 30, 30}, {230, 200, 40}}, background_colors[2][3] = {{90, 90, 95}, {40, 60, 160}};
  std::vector<align::ColorView> views;
  for (int k = 0; k < 6; ++k) {
    const double a = 2 * M_PI * k / 6;
    align::ColorView v{.frame = k, .T_world_camera = lookAt({0.6 * std::cos(a), 0.6 * std::sin(a), 0.45}, Eigen::Vector3d::Zero()),
                       .intrinsics = K};
    const Eigen::Isometry3d T_camera_object = v.T_world_camera.inverse() * T_true;
    v.box = align::projectedBox(mesh, T_camera_object, K, 40);
    const std::vector<uint8_t> inside = silhouetteMask(mesh, T_camera_object, K, v.box);
    for (size_t i = 0; i < v.box.pixels(); ++i) {
      const bool object = (u01(rng) < noise) != bool(inside[i]);
      v.bins.push_back(align::colorBin((object ? object_colors : background_colors)[u01(rng) < 0.5], 16));
    }
    v.excluded.assign(v.box.pixels(), 0);
    views.push_back(std::move(v));
  }
  return views;
}

const Eigen::Isometry3d kBoxPose =
    Eigen::Translation3d(0.02, -0.01, 0.03) * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ());

// The fit from a pose 1 degree and 2 mm off the true outline comes back to the truth.
TEST(ColorFit, ReturnsToTheTrueOutline) {
  const align::SilhouetteMesh mesh = align::makeSilhouetteMesh(synth::makeBox({0.15f, 0.08f, 0.05f}));
  const Eigen::Isometry3d T_true = kBoxPose;
  const std::vector<align::ColorView> views = outlineViews(mesh, T_true, 0.05, 5);
  const Eigen::Isometry3d T_start =
      T_true * Eigen::Translation3d(Eigen::Vector3d(0.002, -0.002, 0.002) / std::sqrt(3.0)) *
      Eigen::AngleAxisd(M_PI / 180.0, Eigen::Vector3d(1, 1, 0).normalized());
  const align::ColorFit fit = align::fitColor(mesh, views, T_start);
  const Eigen::Isometry3d error = T_true.inverse() * fit.T_world_object;
  EXPECT_LT(Eigen::AngleAxisd(error.linear()).angle() * 180 / M_PI, 0.25);
  EXPECT_LT(error.translation().norm(), 0.0006);
  EXPECT_LT(fit.end_cost, fit.start_cost);
  EXPECT_GT(fit.evaluations, 20);

  std::vector<align::ColorView> bad = views;
  bad[2].excluded.pop_back();
  EXPECT_THROW(align::fitColor(mesh, bad, T_start), Error);
}

// A contest of the true pose and one 15 mm beside it: the disputed pixels are the two strips where
// the outlines differ, and their colours side with the truth by (0.95 - 0.05) log(0.95 / 0.05) =
// 2.65 nats a pixel at 5 % noise; swapping the two negates the evidence; a pose against itself has nothing
// in dispute; colours that ignore the outline give no evidence either way; excluded pixels count
// for nothing.
TEST(ColorFit, OutlineContestSidesWithTheTrueOutline) {
  const align::SilhouetteMesh mesh = align::makeSilhouetteMesh(synth::makeBox({0.15f, 0.08f, 0.05f}));
  const Eigen::Isometry3d T_true = kBoxPose, T_off = T_true * Eigen::Translation3d(0.0, 0.015, 0.0);
  const std::vector<align::ColorView> views = outlineViews(mesh, T_true, 0.05, 7);
  const align::OutlineContest c = align::contestOutlines(mesh, views, T_true, T_off);
  std::printf("true against 15 mm off: %zu of %zu pixels disputed, %.3f nats a pixel\n", c.disputed, c.covered,
              c.evidence);
  EXPECT_GT(c.disputed, 1000u);
  EXPECT_LT(c.disputed, c.covered / 2);
  EXPECT_GT(c.evidence, 2.0);
  EXPECT_LT(c.evidence, 3.5);
  const align::OutlineContest swapped = align::contestOutlines(mesh, views, T_off, T_true);
  EXPECT_EQ(swapped.disputed, c.disputed);
  EXPECT_NEAR(swapped.evidence, -c.evidence, 1e-9);
  const align::OutlineContest same = align::contestOutlines(mesh, views, T_true, T_true);
  EXPECT_EQ(same.disputed, 0u);
  EXPECT_GT(same.covered, 1000u);
  EXPECT_EQ(same.evidence, 0.0);

  // Colour independent of the outline.
  const align::OutlineContest blind = align::contestOutlines(mesh, outlineViews(mesh, T_true, 0.5, 7), T_true, T_off);
  EXPECT_LT(std::abs(blind.evidence), 0.2);

  std::vector<align::ColorView> masked = views;
  masked[0].excluded.assign(masked[0].box.pixels(), 1);
  const align::OutlineContest without_first = align::contestOutlines(mesh, masked, T_true, T_off);
  EXPECT_LT(without_first.disputed, c.disputed);
  EXPECT_LT(without_first.covered, c.covered);
  EXPECT_GT(without_first.evidence, 2.0);
}

}  // namespace
}  // namespace vklabel
