// Real data: the three objects of YCB-Video frame 000001. Each google_16k mesh is first tied to
// the YCB-Video model frame (alignMeshToPoints against points/<object>.xyz), then aligned to the
// scene cloud back-projected from the frame's depth. Acceptance: with 3 clicks taken from the
// ground-truth pose plus up to 1 cm of noise, pose error <= 5 mm and <= 2 degrees. In this view the
// mug's handle is hidden behind its body, so nothing in the data fixes the mug's turn about its axis
// (only the clicks do): for the mug the bound applies to the axis (direction and position) and the
// turn is reported. 1-click (after a table click) must be right whenever it says it is sure.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cstdio>
#include <random>

#include "core/align/cloud.h"
#include "core/align/color_fit.h"
#include "core/align/crop.h"
#include "core/align/mesh_to_points.h"
#include "core/align/one_click.h"
#include "core/align/refine.h"
#include "core/align/table.h"
#include "core/eval/pose_errors.h"
#include "core/io/image_io.h"
#include "core/mesh/mesh_io.h"
#include "tests/support/align_test_util.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;

struct RealObject {
  test::YcbvObject gt;
  Mesh mesh;
  align::MeshToPointsFit frame_fit;  // T_ycbv_mesh
  align::ModelCloud model;
  Eigen::Isometry3d T_camera_mesh;  // ground truth for the mesh
};

class RealData : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const fs::path frames = test::dataPath("ycbv-frames"), models = test::dataPath("ycb-models");
    if (frames.empty() || models.empty()) return;
    frame_ = std::make_unique<test::YcbvFrame>(test::loadYcbvFrame(frames, "000001"));
    for (const auto& o : frame_->objects) {
      RealObject r;
      r.gt = o;
      r.mesh = mesh::loadMesh((models / o.name / "textured.obj").string());
      r.frame_fit = align::alignMeshToPoints(r.mesh, test::readXyz(frames / "points" / (o.name + ".xyz")));
      r.model = align::makeModelCloud(r.mesh);
      r.T_camera_mesh = o.T_camera_object * r.frame_fit.T_points_mesh;
      objects_.push_back(std::move(r));
    }
  }
  static void TearDownTestSuite() {
    objects_.clear();
    frame_.reset();
  }
  void SetUp() override {
    if (!frame_)
      GTEST_SKIP() << test::missingDataReason(test::dataPath("ycbv-frames").empty() ? "ycbv-frames" : "ycb-models");
  }
  static inline std::unique_ptr<test::YcbvFrame> frame_;
  static inline std::vector<RealObject> objects_;
};

// The mug's axis in the google_16k frame: z, through the centre of the body, found by a
// least-squares circle (Kasa 1976) through the samples of a slice below the handle.
Eigen::Vector3d mugAxisPoint(const align::ModelCloud& m) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const SurfacePoint& s : m.samples) {
    if (s.position.z() < 0.005f || s.position.z() > 0.015f) continue;
    const Eigen::Vector3d row(s.position.x(), s.position.y(), 1.0);
    A += row * row.transpose();
    b += row * double(s.position.head<2>().squaredNorm());
  }
  const Eigen::Vector3d x = A.ldlt().solve(b);  // x^2 + y^2 = 2 a x + 2 b y + c
  return Eigen::Vector3d(x[0] / 2, x[1] / 2, 0.04);
}

// ADD (core/eval) over every 8th surface sample; none of the three objects is symmetric.
double addError(const align::ModelCloud& m, const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt) {
  std::vector<Eigen::Vector3d> pts;
  for (size_t i = 0; i < m.samples.size(); i += 8) pts.push_back(m.samples[i].position.cast<double>());
  return eval::add(T_est, T_gt, pts);
}

TEST_F(RealData, MeshFrameMatchesTheYcbVideoPoints) {
  for (const RealObject& r : objects_) {
    std::printf("%-18s mesh -> YCB-Video: RMSE %.2f mm, %.1f %% of the points within 3 mm\n", r.gt.name.c_str(),
                r.frame_fit.rmse_m * 1000, 100 * r.frame_fit.inlier_fraction);
    EXPECT_LT(r.frame_fit.rmse_m, 0.001) << r.gt.name;
    EXPECT_GT(r.frame_fit.inlier_fraction, 0.98) << r.gt.name;
  }
}

TEST_F(RealData, ThreeNoisyClicksRecoverTheGroundTruth) {
  const Frame& f = frame_->frame;
  const align::AlignTarget target =
      align::makeTarget(align::cloudFromDepth(f, Eigen::Isometry3d::Identity()), std::nullopt);
  const Intrinsics& K = f.intrinsics;
  std::mt19937 rng(5);
  for (const RealObject& r : objects_) {
    // Clicks: visible, unoccluded model points at the true pose, perturbed by up to 1 cm.
    const auto unoccluded = [&](const Eigen::Vector3d& p_obj) {
      const Eigen::Vector3d p = r.T_camera_mesh * p_obj;
      const int u = int(std::lround(K.fx * p.x() / p.z() + K.cx)), v = int(std::lround(K.fy * p.y() / p.z() + K.cy));
      if (u < 0 || v < 0 || u >= K.width || v >= K.height) return false;
      const float d = f.depth.at(u, v);
      return d > 0 && std::abs(d - p.z()) < 0.01;
    };
    const std::vector<uint32_t> visible =
        test::facingSamples(r.model, r.T_camera_mesh.inverse().translation(), unoccluded);
    ASSERT_GT(visible.size(), 100u) << r.gt.name;
    const bool mug = r.gt.name == "025_mug";
    for (int trial = 0; trial < 3; ++trial) {
      const std::vector<Eigen::Vector3d> model_pts = test::spreadTriple(r.model, visible, rng);
      std::vector<Eigen::Vector3d> scene_pts;
      for (const auto& p : model_pts) scene_pts.push_back(r.T_camera_mesh * p + test::ballNoise(rng, 0.01));
      const align::PoseFit fit = align::alignThreePoint(target, r.model, scene_pts, model_pts);
      const test::PoseError e = test::poseError(fit.T_world_object, r.T_camera_mesh);
      const double add = addError(r.model, fit.T_world_object, r.T_camera_mesh);
      std::printf("%-18s 3-point: %.2f mm %.2f deg, ADD %.2f mm, RMSE %.2f mm inliers %.1f %% overlap %.1f %% %s\n",
                  r.gt.name.c_str(), e.translation_m * 1000, e.rotation_deg, add * 1000, fit.quality.rmse_m * 1000,
                  100 * fit.quality.inlier_fraction, 100 * fit.quality.overlap, fit.quality.passed ? "pass" : "FAIL");
      EXPECT_TRUE(fit.quality.passed) << r.gt.name;
      EXPECT_LE(add, 0.005) << r.gt.name;
      if (!mug) {
        EXPECT_LE(e.translation_m, 0.005) << r.gt.name;
        EXPECT_LE(e.rotation_deg, 2.0) << r.gt.name;
        continue;
      }
      const Eigen::Vector3d c = mugAxisPoint(r.model);
      const double shift = (fit.T_world_object * c - r.T_camera_mesh * c).norm();
      const Eigen::Vector3d z_est = fit.T_world_object.linear().col(2), z_gt = r.T_camera_mesh.linear().col(2);
      const double tilt = std::acos(std::min(1.0, z_est.dot(z_gt))) * 180 / M_PI;
      std::printf("%-18s   axis: %.2f mm %.2f deg off (the turn about it is what the clicks gave)\n", "", shift * 1000,
                  tilt);
      EXPECT_LE(shift, 0.005);
      EXPECT_LE(tilt, 2.0);
    }
  }
}

// As a person would: click the table first (pixel 560, 330 is desk right of the foam brick).
align::TablePlane tablePlane(const Frame& f, const align::SceneCloud& cloud) {
  const double d = f.depth.at(560, 330);
  const Eigen::Vector3d table_click((560 - f.intrinsics.cx) / f.intrinsics.fx * d,
                                    (330 - f.intrinsics.cy) / f.intrinsics.fy * d, d);
  return align::fitTablePlane(cloud, table_click);
}

// The frame's points above the table, as 1-click and the GUI align against after a table click.
align::AlignTarget tableTarget(const Frame& f) {
  const align::SceneCloud cloud = align::cloudFromDepth(f, Eigen::Isometry3d::Identity());
  return align::makeTarget(cloud, tablePlane(f, cloud).T_world_table);
}

// The direction the depth constrains least: the translation along which the point-to-plane error
// of the points at the true pose grows slowest (smallest eigenvector of the translation block of
// the information matrix).
Eigen::Vector3d weakestTranslation(const std::vector<Eigen::Vector3f>& points, const align::ModelCloud& m,
                                   const Eigen::Isometry3d& T) {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3f& p : points) {
    const int64_t j = m.index.nearest(T.inverse().cast<float>() * p, 0.005f);
    if (j < 0) continue;
    const Eigen::Vector3d n = T.linear() * m.samples[size_t(j)].normal.cast<double>();
    H += n * n.transpose();
  }
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(H).eigenvectors().col(0);
}

// Refinement with the frame's colour (coloured ICP) started 5 mm off along the direction the depth
// constrains least, both ways, lands on the ground truth for the two boxes (the mug is plain red:
// no print to use). On this frame the boxes' visible edges pin that direction for the depth alone
// as well (both numbers are printed); the free slide itself is Icp.ColourPinsTheSlideAlongAFlatFace.
TEST_F(RealData, ColouredRefinementFromFiveMillimetresOff) {
  const align::AlignTarget target = tableTarget(frame_->frame);
  ASSERT_FALSE(target.colors.empty());
  for (const RealObject& r : objects_) {
    if (r.gt.name == "025_mug") continue;
    std::vector<Eigen::Vector3f> crop;
    for (uint32_t i : align::cropNearModel(target.points, r.model, r.T_camera_mesh, {})) crop.push_back(target.points[i]);
    const Eigen::Vector3d weak = weakestTranslation(crop, r.model, r.T_camera_mesh);
    for (const double sign : {1.0, -1.0}) {
      const Eigen::Isometry3d start = Eigen::Translation3d(sign * 0.005 * weak) * r.T_camera_mesh;
      double add[2];
      for (const bool colour : {false, true}) {
        align::RefineOptions o;
        if (!colour) o.icp.color_weight_m = 0.0;
        const align::PoseFit fit = align::refinePose(target, r.model, start, o);
        add[colour] = addError(r.model, fit.T_world_object, r.T_camera_mesh);
        EXPECT_TRUE(fit.quality.passed) << r.gt.name;
      }
      std::printf("%-18s started %+.0f mm along its weakest direction: ADD %.2f mm geometry only, %.2f mm coloured\n",
                  r.gt.name.c_str(), sign * 5, add[0] * 1000, add[1] * 1000);
      EXPECT_LE(add[1], 0.001) << r.gt.name;
    }
  }
}

TEST_F(RealData, OneClickIsRightWhenSure) {
  const Frame& f = frame_->frame;
  const align::SceneCloud cloud = align::cloudFromDepth(f, Eigen::Isometry3d::Identity());
  const align::TablePlane table = tablePlane(f, cloud);
  std::printf("table: normal [%.3f %.3f %.3f], %zu inliers, RMS %.2f mm\n", table.normal.x(), table.normal.y(),
              table.normal.z(), table.inliers, table.rms_m * 1000);
  // With colour, and without it (a depth-only sensor; no scene colour means no colour term): none
  // of the three is declared symmetric, so a twin that only colour tells apart must leave it unsure.
  for (const bool colour : {true, false}) {
    align::AlignTarget target = align::makeTarget(cloud, table.T_world_table);
    if (!colour) target.colors.clear();
    std::mt19937 rng(9);
    int sure = 0;
    for (const RealObject& r : objects_) {
      const Eigen::Vector3d eye = r.T_camera_mesh.inverse().translation();
      const std::vector<uint32_t> visible =
          test::facingSamples(r.model, eye, [](const Eigen::Vector3d&) { return true; });
      for (int trial = 0; trial < 2; ++trial) {
        const uint32_t i = visible[std::uniform_int_distribution<size_t>(0, visible.size() - 1)(rng)];
        const Eigen::Vector3d click = r.T_camera_mesh * r.model.samples[i].position.cast<double>();
        const auto t0 = std::chrono::steady_clock::now();
        const align::OneClickResult oc = align::alignOneClick(target, r.model, click);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        const test::PoseError e = test::poseError(oc.best.T_world_object, r.T_camera_mesh);
        const double add = addError(r.model, oc.best.T_world_object, r.T_camera_mesh);
        std::printf("%-9s %-18s 1-click: %.2f mm %.2f deg, ADD %.2f mm, score %.3f (runner-up %.3f) %s %s (%.0f ms)\n",
                    colour ? "colour" : "no colour", r.gt.name.c_str(), e.translation_m * 1000, e.rotation_deg,
                    add * 1000, oc.best_score, oc.runner_up_score, oc.sure ? "sure" : "unsure:", oc.reason.c_str(), ms);
        if (!oc.sure) continue;
        ++sure;
        EXPECT_LE(add, 0.010) << r.gt.name << ": a sure answer must be right";
      }
    }
    std::printf("1-click %s: %d of %d answers sure (a single view leaves these three ambiguous or nearly)\n",
                colour ? "with colour" : "without colour", sure, 2 * int(objects_.size()));
  }
}

// The colour fit on the real frame (its colour is registered to its depth): each ground-truth
// pose perturbed by 1 degree and 2 mm (standard deviations per axis) and fitted back from this one
// view, with histograms taken at the perturbed pose and the other objects' pixels excluded, as
// `align` does. The label IoU against the dataset's label image must rise on the whole and for
// almost every pose: the one loss seen (the red foam brick beside a red mug, whose colours the
// perturbed mask mixes) stays within 0.01.
TEST_F(RealData, ColorFitMovesPerturbedPosesTowardsTheLabels) {
  const Frame& f = frame_->frame;
  const ImageGray8 label = io::readPngGray8((test::dataPath("ycbv-frames") / "000001-label.png").string());
  std::mt19937 rng(1);
  std::normal_distribution<double> rotation(0.0, M_PI / 180.0), translation(0.0, 0.002);
  double before_sum = 0, after_sum = 0;
  int fits = 0;
  for (const RealObject& o : objects_) {
    const align::SilhouetteMesh mesh = align::makeSilhouetteMesh(o.mesh);
    align::ColorView v{.frame = 0, .T_world_camera = Eigen::Isometry3d::Identity(), .intrinsics = f.intrinsics};
    v.box = align::projectedBox(mesh, o.T_camera_mesh, f.intrinsics, 25);
    v.bins = align::colorBins(f.color, v.box, 16);
    v.excluded.assign(v.box.pixels(), 0);
    align::SilhouetteBuffers buffers;
    for (const RealObject& other : objects_) {
      if (&other == &o) continue;
      for (uint32_t i : align::rasterSilhouette(align::makeSilhouetteMesh(other.mesh), other.T_camera_mesh.cast<float>(),
                                                f.intrinsics, v.box, buffers))
        v.excluded[i] = 1;
    }
    auto iou = [&](const Eigen::Isometry3d& T_camera_mesh) {
      std::vector<uint8_t> in(v.box.pixels(), 0);
      for (uint32_t i : align::rasterSilhouette(mesh, T_camera_mesh.cast<float>(), f.intrinsics, v.box, buffers))
        in[i] = 1;
      size_t both = 0, either = 0;
      for (size_t i = 0; i < v.box.pixels(); ++i) {
        if (v.excluded[i]) continue;
        const bool truth = label.at(v.box.u0 + int(i % size_t(v.box.width)), v.box.v0 + int(i / size_t(v.box.width))) ==
                           o.gt.class_id;
        both += truth && in[i], either += truth || in[i];
      }
      return double(both) / double(either);
    };
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::Vector3d w(rotation(rng), rotation(rng), rotation(rng));
      const Eigen::Vector3d t(translation(rng), translation(rng), translation(rng));
      const Eigen::Isometry3d T_start =
          o.T_camera_mesh * Eigen::Translation3d(t) * Eigen::AngleAxisd(w.norm(), w.normalized());
      const align::ColorFit fit = align::fitColor(mesh, {v}, T_start);
      const double before = iou(T_start), after = iou(fit.T_world_object);
      std::printf("  %-20s IoU %.4f -> %.4f (%d evaluations)\n", o.gt.name.c_str(), before, after, fit.evaluations);
      EXPECT_GT(after, before - 0.01) << o.gt.name << ", trial " << trial;
      before_sum += before, after_sum += after, ++fits;
    }
  }
  ASSERT_EQ(fits, 9);
  EXPECT_GT(after_sum / fits, before_sum / fits + 0.02);
}

}  // namespace
}  // namespace vklabel
