// Alignment on a synthetic scene with exact ground truth (vklabel synth, 320x240, 8 frames, Kinect
// noise): the scene cloud is the log's frames back-projected with the ground-truth trajectory.
// Acceptance: table normal within 1 degree and offset within 2 mm; 3 clicks perturbed by up to
// 1 cm give pose errors <= 3 mm and <= 1 degree for every object; 1-click succeeds for >= 90 % of
// clicks anywhere on the objects' visible surface.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/align/cloud.h"
#include "core/align/color_refine.h"
#include "core/align/crop.h"
#include "core/align/one_click.h"
#include "core/align/refine.h"
#include "core/align/table.h"
#include "core/eval/pose_errors.h"
#include "core/io/camera_file.h"
#include "core/io/frame_source.h"
#include "core/io/trajectory_io.h"
#include "core/mesh/object_library.h"
#include "core/scene/scene.h"
#include "tests/support/align_test_util.h"
#include "tests/support/synth_scene.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;

struct SynthObjectData {
  ObjectInstance gt;
  align::ModelCloud model;
  std::vector<uint32_t> visible;  // cloud points on the object's surface (within 2 mm)
};

class SynthAlign : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const fs::path models = test::dataPath("ycb-models");
    if (models.empty()) return;
    dir_ = test::sharedAlignScene(models);
    scene_ = std::make_unique<scene::Scene>(scene::loadScene(dir_.string()));
    cloud_ = align::loadSceneCloud(*scene_, {});
    mesh::MeshCache meshes;
    for (const ObjectInstance& o : scene::loadObjects(scene_->path(scene_->files.objects))) {
      SynthObjectData d;
      d.gt = o;
      d.model = align::makeModelCloud(*meshes.get(o.mesh_path));
      d.visible = align::cropNearModel(cloud_.positions, d.model, o.T_world_object, {.distance_m = 0.002});
      objects_.push_back(std::move(d));
    }
  }
  static void TearDownTestSuite() {
    objects_.clear();
    scene_.reset();
  }
  void SetUp() override {
    if (!scene_) GTEST_SKIP() << test::missingDataReason("ycb-models");
  }
  static inline fs::path dir_;
  static inline std::unique_ptr<scene::Scene> scene_;
  static inline align::SceneCloud cloud_;
  static inline std::vector<SynthObjectData> objects_;
};

// ADD (core/eval) over every 8th surface sample; no object of this scene is declared symmetric.
double addError(const align::ModelCloud& m, const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt) {
  std::vector<Eigen::Vector3d> pts;
  for (size_t i = 0; i < m.samples.size(); i += 8) pts.push_back(m.samples[i].position.cast<double>());
  return eval::add(T_est, T_gt, pts);
}

TEST_F(SynthAlign, TablePlaneFromOneClick) {
  ASSERT_TRUE(scene_->T_world_table);
  const Eigen::Isometry3d& T_wt = *scene_->T_world_table;
  // Click table points away from the objects, in a few places.
  std::mt19937 rng(3);
  int clicks = 0;
  for (size_t i = 0; i < cloud_.size() && clicks < 4; i += 997) {
    const Eigen::Vector3d p = cloud_.positions[i].cast<double>();
    const Eigen::Vector3d pt = T_wt.inverse() * p;
    if (std::abs(pt.z()) > 0.004 || pt.head<2>().norm() > 0.35) continue;
    bool clear = true;
    for (const auto& o : objects_)
      clear = clear && (o.gt.T_world_object.translation() - p).head<2>().norm() > 0.12;
    if (!clear) continue;
    ++clicks;
    const align::TablePlane t = align::fitTablePlane(cloud_, p);
    const Eigen::Vector3d n_true = T_wt.linear().col(2);
    const double angle = std::acos(std::min(1.0, t.normal.dot(n_true))) * 180 / M_PI;
    const double offset = t.distance(T_wt.translation());
    std::printf("table click %d: normal error %.3f deg, offset error %.2f mm, %zu inliers of %zu, RMS %.2f mm\n",
                clicks, angle, offset * 1000, t.inliers, t.region, t.rms_m * 1000);
    EXPECT_LE(angle, 1.0);
    EXPECT_LE(std::abs(offset), 0.002);
  }
  EXPECT_EQ(clicks, 4) << "found table points to click";
}

TEST_F(SynthAlign, ThreeNoisyClicksGiveMillimetrePoses) {
  const align::AlignTarget target = align::makeTarget(cloud_, scene_->T_world_table);
  std::mt19937 rng(17);
  double worst_t = 0, worst_r = 0;
  for (const SynthObjectData& o : objects_) {
    ASSERT_GT(o.visible.size(), 50u) << o.gt.object;
    const Eigen::Isometry3d& T_gt = o.gt.T_world_object;
    // Three visible points as a person would click them, on the scene and on the model, each
    // click off by up to 1 cm.
    std::vector<uint32_t> candidates;
    align::ModelCloud picks;  // scene points in the object frame, to reuse spreadTriple
    for (uint32_t i : o.visible)
      picks.samples.push_back(
          {(T_gt.inverse() * cloud_.positions[i].cast<double>()).cast<float>(), Eigen::Vector3f::UnitZ()});
    for (uint32_t k = 0; k < picks.samples.size(); ++k) candidates.push_back(k);
    for (int trial = 0; trial < 2; ++trial) {
      const std::vector<Eigen::Vector3d> exact = test::spreadTriple(picks, candidates, rng);
      std::vector<Eigen::Vector3d> scene_pts, model_pts;
      for (const auto& m : exact) {
        scene_pts.push_back(T_gt * m + test::ballNoise(rng, 0.01));
        model_pts.push_back(m + test::ballNoise(rng, 0.01));
      }
      const auto t0 = std::chrono::steady_clock::now();
      const align::PoseFit fit = align::alignThreePoint(target, o.model, scene_pts, model_pts);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      const test::PoseError e = test::poseError(fit.T_world_object, T_gt);
      std::printf("%-20s #%d 3-point: %.2f mm %.3f deg  RMSE %.2f mm inliers %.1f %% overlap %.1f %% %s (%.0f ms)\n",
                  o.gt.object.c_str(), o.gt.instance_id, e.translation_m * 1000, e.rotation_deg,
                  fit.quality.rmse_m * 1000, 100 * fit.quality.inlier_fraction, 100 * fit.quality.overlap,
                  fit.quality.passed ? "pass" : "FAIL", ms);
      EXPECT_LE(e.translation_m, 0.003) << o.gt.object;
      EXPECT_LE(e.rotation_deg, 1.0) << o.gt.object;
      EXPECT_LE(addError(o.model, fit.T_world_object, T_gt), 0.005) << o.gt.object;
      EXPECT_TRUE(fit.quality.passed) << o.gt.object;
      worst_t = std::max(worst_t, e.translation_m), worst_r = std::max(worst_r, e.rotation_deg);
    }
  }
  std::printf("3-point worst: %.2f mm, %.3f deg\n", worst_t * 1000, worst_r);
}

TEST_F(SynthAlign, OneClickAnywhereOnTheVisibleSurface) {
  const align::AlignTarget target = align::makeTarget(cloud_, scene_->T_world_table);
  std::mt19937 rng(23);
  int runs = 0, successes = 0;
  for (const SynthObjectData& o : objects_) {
    const Eigen::Isometry3d& T_gt = o.gt.T_world_object;
    for (int trial = 0; trial < 3; ++trial) {
      const uint32_t i = o.visible[std::uniform_int_distribution<size_t>(0, o.visible.size() - 1)(rng)];
      const auto t0 = std::chrono::steady_clock::now();
      const align::OneClickResult r = align::alignOneClick(target, o.model, cloud_.positions[i].cast<double>());
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      const test::PoseError e = test::poseError(r.best.T_world_object, T_gt);
      const bool ok = r.sure && e.translation_m <= 0.005 && e.rotation_deg <= 2.0;
      const double add = addError(o.model, r.best.T_world_object, T_gt);
      EXPECT_TRUE(!r.sure || add <= 0.010) << o.gt.object << ": sure and wrong, ADD " << add * 1000 << " mm";
      ++runs;
      successes += ok;
      std::printf("%-20s #%d 1-click: %6.2f mm %7.3f deg ADD-S %.2f mm score %.3f / %.3f colour %.2f %s %s (%.0f ms)\n",
                  o.gt.object.c_str(), o.gt.instance_id, e.translation_m * 1000, e.rotation_deg,
                  1000 * align::surfaceDistance(o.model, r.best.T_world_object, T_gt, 4).mean_m, r.best_score,
                  r.runner_up_score, r.best_color.value_or(-9), ok ? "ok" : "MISS", r.reason.c_str(), ms);
    }
  }
  std::printf("1-click: %d of %d succeeded\n", successes, runs);
  EXPECT_GE(successes, 0.9 * runs);
}

// Every action through `vklabel align`, on a copy of the scene without its ground-truth objects.
TEST_F(SynthAlign, CommandLine) {
  const fs::path dir = test::freshOutputDir("align-cli");  // beside the original: relative mesh paths hold
  fs::copy(dir_, dir, fs::copy_options::recursive);
  fs::remove(dir / "objects.yaml");
  const std::string cli = test::vklabelBinary() + " align " + dir.string() + " ";
  const auto run = [&](const std::string& args, std::string* out = nullptr) {
    std::string text;
    const int rc = test::runCommand(cli + args, &text);
    if (out) *out = text;
    return rc;
  };
  const auto point = [](const Eigen::Vector3d& p) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "%.6f,%.6f,%.6f", p.x(), p.y(), p.z());
    return std::string(buf);
  };
  std::string out;

  // table: a table point away from the objects.
  Eigen::Vector3d click = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < cloud_.size(); i += 101) {
    const Eigen::Vector3d p = cloud_.positions[i].cast<double>();
    bool clear = std::abs(p.z()) < 0.003 && p.head<2>().norm() < 0.3;
    for (const auto& o : objects_)
      clear = clear && (o.gt.T_world_object.translation() - p).head<2>().norm() > 0.12;
    if (clear) {
      click = p;
      break;
    }
  }
  ASSERT_EQ(run("table --click " + point(click), &out), 0) << out;
  const scene::Scene s = scene::loadScene(dir.string());
  ASSERT_TRUE(s.T_world_table);
  EXPECT_GT(s.T_world_table->linear().col(2).z(), 0.9998);

  // 3point on both mugs (two instances of one mesh) and, from a file, the cracker box.
  std::mt19937 rng(31);
  std::vector<int> mugs;
  for (size_t k = 0; k < objects_.size(); ++k)
    if (objects_[k].gt.object == "025_mug") mugs.push_back(int(k));
  ASSERT_EQ(mugs.size(), 2u);
  const auto clicks = [&](const SynthObjectData& o, std::string& scene_arg, std::string& model_arg, std::string& file) {
    const Eigen::Isometry3d& T = o.gt.T_world_object;
    std::vector<Eigen::Vector3d> picked;
    for (int k = 0; k < 3; ++k) {
      const uint32_t i = o.visible[(k * o.visible.size()) / 3 + o.visible.size() / 6];
      picked.push_back(T.inverse() * cloud_.positions[i].cast<double>());
    }
    scene_arg = model_arg = file = "";
    for (const auto& m : picked) {
      const Eigen::Vector3d sp = T * m + test::ballNoise(rng, 0.005);
      if (!scene_arg.empty()) {
        scene_arg += ';';
        model_arg += ';';
      }
      scene_arg += point(sp);
      model_arg += point(m);
      file += point(sp) + " " + point(m) + "\n";
    }
  };
  std::string sp, mp, file;
  for (int k : mugs) {
    clicks(objects_[size_t(k)], sp, mp, file);
    ASSERT_EQ(run("3point --object 025_mug --scene-points \"" + sp + "\" --model-points \"" + mp + "\"", &out), 0)
        << out;
    EXPECT_NE(out.find("-> pass"), std::string::npos) << out;
  }
  clicks(objects_[0], sp, mp, file);
  ASSERT_EQ(objects_[0].gt.object, "003_cracker_box");
  const fs::path points_file = dir / "cracker.txt";
  std::ofstream(points_file) << "# scene x y z, model x y z\n" << file;
  ASSERT_EQ(run("3point --object 003_cracker_box --points-file " + points_file.string(), &out), 0) << out;

  ASSERT_EQ(run("list", &out), 0) << out;
  EXPECT_NE(out.find("025_mug"), out.rfind("025_mug")) << "two mug instances listed:\n" << out;
  auto placed = scene::loadObjects(s.path(s.files.objects));
  ASSERT_EQ(placed.size(), 3u);
  EXPECT_EQ(placed[0].instance_id, 1);
  EXPECT_EQ(placed[1].instance_id, 2);
  EXPECT_EQ(placed[1].class_id, objects_[size_t(mugs[1])].gt.class_id);
  for (size_t k = 0; k < 3; ++k) {
    const SynthObjectData& truth = objects_[size_t(k < 2 ? mugs[k] : 0)];
    const test::PoseError e = test::poseError(placed[k].T_world_object, truth.gt.T_world_object);
    EXPECT_LE(e.translation_m, 0.003) << placed[k].object;
    EXPECT_LE(e.rotation_deg, 1.0) << placed[k].object;
    ASSERT_TRUE(placed[k].fit);
    EXPECT_EQ(placed[k].fit->method, "3-point");
  }

  // remove, then 1click reuses the free id; earlier alignments stay.
  ASSERT_EQ(run("remove --instance 1", &out), 0) << out;
  const SynthObjectData& sugar = objects_[1];
  ASSERT_EQ(sugar.gt.object, "004_sugar_box");
  const Eigen::Vector3d on_sugar = cloud_.positions[sugar.visible[sugar.visible.size() / 2]].cast<double>();
  ASSERT_EQ(run("1click --object 004_sugar_box --click " + point(on_sugar), &out), 0) << out;
  placed = scene::loadObjects(s.path(s.files.objects));
  ASSERT_EQ(placed.size(), 3u);
  EXPECT_EQ(placed[2].instance_id, 1);
  EXPECT_EQ(placed[2].fit->method, "1-click");
  EXPECT_LE(test::poseError(placed[2].T_world_object, sugar.gt.T_world_object).translation_m, 0.003);

  // Bad input: one-line errors, exit status 1, the objects file untouched.
  EXPECT_EQ(run("3point --object 025_mug --scene-points \"0,0,0;0.1,0,0;0.2,0,0\" --model-points \"" + mp + "\"", &out),
            1);
  EXPECT_NE(out.find("vklabel: error: landmarks: the scene points are collinear"), std::string::npos) << out;
  EXPECT_EQ(run("3point --object nothing --scene-points \"" + sp + "\" --model-points \"" + mp + "\"", &out), 1);
  EXPECT_NE(out.find("unknown object 'nothing'"), std::string::npos) << out;
  EXPECT_EQ(run("3point --object 003_cracker_box --scene-points \"" + sp + "\" --model-points \"" + mp +
                    "\" --views 4 --views-merge frames",
                &out),
            1);
  EXPECT_NE(out.find("--views-merge: 'frames' is not a way to add the views"), std::string::npos) << out;
  // 3point on the log frames that see the landmarks instead of the cloud there (then removed again).
  ASSERT_EQ(run("3point --object 003_cracker_box --scene-points \"" + sp + "\" --model-points \"" + mp +
                    "\" --views 4 --views-merge replace",
                &out),
            0)
      << out;
  EXPECT_NE(out.find("log frame(s) that see the landmark nearest their centroid added around it (replace)"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("-> pass"), std::string::npos) << out;
  const std::vector<ObjectInstance> with_views = scene::loadObjects(s.path(s.files.objects));
  ASSERT_EQ(with_views.size(), 4u);
  EXPECT_LE(test::poseError(with_views.back().T_world_object, objects_[0].gt.T_world_object).translation_m, 0.003);
  ASSERT_EQ(run("remove --instance " + std::to_string(with_views.back().instance_id), &out), 0) << out;
  EXPECT_EQ(run("remove --instance 99", &out), 1);
  EXPECT_NE(out.find("no instance 99"), std::string::npos) << out;
  EXPECT_EQ(scene::loadObjects(s.path(s.files.objects)).size(), 3u);

  // The colour fit: one line after each placement where it runs; none with --no-color-fit; not
  // run on a log whose camera file says its colour is not registered to its depth.
  const std::string cracker = "3point --object 003_cracker_box --points-file " + points_file.string();
  ASSERT_EQ(run(cracker, &out), 0) << out;
  EXPECT_NE(out.find("vklabel align: colour fit: "), std::string::npos) << out;
  EXPECT_EQ(out.find("colour fit: not run"), std::string::npos) << out;
  const auto removeLast = [&] {
    ASSERT_EQ(run("remove --instance " + std::to_string(scene::loadObjects(s.path(s.files.objects)).back().instance_id),
                  &out),
              0)
        << out;
  };
  removeLast();
  ASSERT_EQ(run(cracker + " --no-color-fit", &out), 0) << out;
  EXPECT_EQ(out.find("colour fit"), std::string::npos) << out;
  removeLast();
  io::CameraFile camera = io::readCameraFile((dir / "log" / "camera.yaml").string());
  camera.color_registered = false;
  io::writeCameraFile((dir / "log" / "camera.yaml").string(), camera);
  ASSERT_EQ(run(cracker, &out), 0) << out;
  EXPECT_NE(out.find("colour fit: not run: the log's colour is not registered to its depth"), std::string::npos)
      << out;
  removeLast();
}

// Alignment scripted from images: pixels of one log frame through `pick`, `3point --pixels` and
// `1click --pixel`, and the policy for failed fits (exit 1, nothing stored, unless --accept-failed).
TEST_F(SynthAlign, PixelWorkflow) {
  const fs::path dir = test::freshOutputDir("align-pixels");  // beside the original: relative mesh paths hold
  fs::copy(dir_, dir, fs::copy_options::recursive);
  fs::remove(dir / "objects.yaml");
  const scene::Scene s = scene::loadScene(dir.string());
  const auto run = [&](const std::string& args, std::string* out) {
    return test::runCommand(test::vklabelBinary() + " align " + dir.string() + " " + args, out);
  };
  const auto log = io::openLog(s.path(s.files.log));
  const Trajectory traj = io::readTrajectory(s.path(s.files.trajectory));
  ASSERT_EQ(traj.size(), log->size());

  // Pixels of frame f on an object's visible surface away from its edges (the 5x5 window within 5
  // mm of the centre's depth), each with its world point: the centre's depth through the pose.
  struct Pixel {
    int u, v;
    Eigen::Vector3d world;
  };
  const auto objectPixels = [&](const SynthObjectData& o, const Frame& f, const Eigen::Isometry3d& T_wc) {
    std::vector<Pixel> out;
    const Intrinsics& K = f.intrinsics;
    for (uint32_t i : o.visible) {
      const Eigen::Vector3d c = T_wc.inverse() * cloud_.positions[i].cast<double>();
      const int u = int(std::lround(K.fx * c.x() / c.z() + K.cx)), v = int(std::lround(K.fy * c.y() / c.z() + K.cy));
      if (u < 2 || v < 2 || u >= K.width - 2 || v >= K.height - 2) continue;
      const double d = f.depth.at(u, v);
      bool smooth = std::abs(d - c.z()) < 0.003;
      for (int dv = -2; dv <= 2 && smooth; ++dv)
        for (int du = -2; du <= 2; ++du) smooth = smooth && std::abs(f.depth.at(u + du, v + dv) - d) < 0.005;
      if (smooth)
        out.push_back({u, v, T_wc * Eigen::Vector3d((u - K.cx) / K.fx * d, (v - K.cy) / K.fy * d, d)});
    }
    return out;
  };
  // The frame that sees most of the object.
  const auto bestFrame = [&](const SynthObjectData& o, std::vector<Pixel>& pixels) {
    int best = -1;
    for (size_t k = 0; k < log->size(); ++k) {
      std::vector<Pixel> p = objectPixels(o, log->read(k), traj.poses[k].T_world_camera);
      if (p.size() > pixels.size()) pixels = std::move(p), best = int(k);
    }
    return best;
  };
  // Three pixels far apart and far from collinear, "u,v;u,v;u,v", and their points on the model.
  const auto spread = [](const std::vector<Pixel>& p, const Eigen::Isometry3d& T_gt, std::string& pixels,
                         std::string& model_points) {
    size_t a = 0, b = 0, c = 0;
    for (size_t i = 0; i < p.size(); ++i)
      if ((p[i].world - p[a].world).norm() > (p[b].world - p[a].world).norm()) b = i;
    const Eigen::Vector3d ab = (p[b].world - p[a].world).normalized();
    const auto off = [&](size_t i) { return ((p[i].world - p[a].world) - (p[i].world - p[a].world).dot(ab) * ab).norm(); };
    for (size_t i = 0; i < p.size(); ++i)
      if (off(i) > off(c)) c = i;
    pixels = model_points = "";
    for (size_t i : {a, b, c}) {
      const Eigen::Vector3d m = T_gt.inverse() * p[i].world;
      char buf[128];
      std::snprintf(buf, sizeof(buf), "%s%d,%d", pixels.empty() ? "" : ";", p[i].u, p[i].v);
      pixels += buf;
      std::snprintf(buf, sizeof(buf), "%s%.6f,%.6f,%.6f", model_points.empty() ? "" : ";", m.x(), m.y(), m.z());
      model_points += buf;
    }
  };
  std::string out;

  // pick: the world points of the pixels.
  const SynthObjectData& cracker = objects_[0];
  ASSERT_EQ(cracker.gt.object, "003_cracker_box");
  std::vector<Pixel> pixels;
  const int f = bestFrame(cracker, pixels);
  ASSERT_GT(pixels.size(), 200u);
  const Pixel& px = pixels[pixels.size() / 2];
  ASSERT_EQ(run("pick --frame " + std::to_string(f) + " --pixel " + std::to_string(px.u) + "," + std::to_string(px.v), &out), 0)
      << out;
  Eigen::Vector3d picked;
  char comma;
  std::istringstream(out) >> picked.x() >> comma >> picked.y() >> comma >> picked.z();
  EXPECT_LT((picked - px.world).norm(), 0.003) << out;

  // 3point from three pixels: the cracker box within the 3-point tolerances.
  std::string scene_pixels, model_points;
  spread(pixels, cracker.gt.T_world_object, scene_pixels, model_points);
  const std::string frame_arg = " --frame " + std::to_string(f);
  ASSERT_EQ(run("3point --object 003_cracker_box" + frame_arg + " --pixels \"" + scene_pixels + "\" --model-points \"" +
                    model_points + "\"",
                &out),
            0)
      << out;
  EXPECT_NE(out.find("-> pass"), std::string::npos) << out;
  auto placed = scene::loadObjects(s.path(s.files.objects));
  ASSERT_EQ(placed.size(), 1u);
  test::PoseError e = test::poseError(placed[0].T_world_object, cracker.gt.T_world_object);
  EXPECT_LE(e.translation_m, 0.003) << out;
  EXPECT_LE(e.rotation_deg, 1.0) << out;

  // 1click from one pixel on the sugar box.
  const SynthObjectData& sugar = objects_[1];
  ASSERT_EQ(sugar.gt.object, "004_sugar_box");
  std::vector<Pixel> sugar_pixels;
  const int f_sugar = bestFrame(sugar, sugar_pixels);
  ASSERT_GT(sugar_pixels.size(), 50u);
  const Pixel& sp = sugar_pixels[sugar_pixels.size() / 2];
  ASSERT_EQ(run("1click --object 004_sugar_box --frame " + std::to_string(f_sugar) + " --pixel " + std::to_string(sp.u) + "," +
                    std::to_string(sp.v),
                &out),
            0)
      << out;
  placed = scene::loadObjects(s.path(s.files.objects));
  ASSERT_EQ(placed.size(), 2u);
  e = test::poseError(placed[1].T_world_object, sugar.gt.T_world_object);
  EXPECT_LE(e.translation_m, 0.003) << out;
  EXPECT_LE(e.rotation_deg, 1.0) << out;

  // A failing 3-point fit (the sugar box's pixels, the cracker box's model points): refused,
  // nothing stored; with --accept-failed stored, marked failed.
  std::string sugar_pixel_arg, unused;
  spread(sugar_pixels, sugar.gt.T_world_object, sugar_pixel_arg, unused);
  const std::string wrong = "3point --object 003_cracker_box --frame " + std::to_string(f_sugar) + " --pixels \"" +
                            sugar_pixel_arg + "\" --model-points \"" + model_points + "\"";
  EXPECT_EQ(run(wrong, &out), 1) << out;
  EXPECT_NE(out.find("3point: refused, nothing stored"), std::string::npos) << out;
  EXPECT_EQ(scene::loadObjects(s.path(s.files.objects)).size(), 2u);
  ASSERT_EQ(run(wrong + " --accept-failed", &out), 0) << out;
  EXPECT_NE(out.find("warning: 3point failed its checks"), std::string::npos) << out;
  placed = scene::loadObjects(s.path(s.files.objects));
  ASSERT_EQ(placed.size(), 3u);
  ASSERT_TRUE(placed[2].fit);
  EXPECT_FALSE(placed[2].fit->passed);

  // 1click of the wrong mesh on the sugar box: unsure or failed, refused, nothing stored.
  const std::string sugar_pixel = " --frame " + std::to_string(f_sugar) + " --pixel " + std::to_string(sp.u) + "," +
                                  std::to_string(sp.v);
  EXPECT_EQ(run("1click --object 003_cracker_box" + sugar_pixel, &out), 1) << out;
  EXPECT_NE(out.find("1click: refused, nothing stored: unsure, use 3 clicks"), std::string::npos) << out;
  EXPECT_EQ(scene::loadObjects(s.path(s.files.objects)).size(), 3u);

  // Points must come one way: world coordinates or pixels with their frame.
  EXPECT_EQ(run("1click --object 004_sugar_box --pixel 10,10", &out), 1);
  EXPECT_NE(out.find("--pixel needs --frame N"), std::string::npos) << out;
  EXPECT_EQ(run("1click --object 004_sugar_box --frame 0 --click 0,0,0", &out), 1);
  EXPECT_NE(out.find("with --click give no --frame"), std::string::npos) << out;
}

// A mug and its twin turned half a turn about the vertical: the depth fit tells them apart only by
// the handle's few points (1-click's near ties), the outline in the colour images by a stretch of
// every view. settleByColor names the true one whichever of the two comes first, and its answer
// lies on the truth.
TEST_F(SynthAlign, ColourTellsAMugFromItsHalfTurnedTwin) {
  const fs::path dir = test::freshOutputDir("align-settle");
  fs::copy(dir_, dir, fs::copy_options::recursive);
  fs::remove(dir / "objects.yaml");  // no placed object masks the mug's windows
  const scene::Scene s = scene::loadScene(dir.string());
  const mesh::ObjectLibrary lib = mesh::ObjectLibrary::load(scene::libraryPath(s));
  const ObjectClass& object = lib.get("025_mug");
  const Mesh mesh = mesh::loadObjectMesh(object);
  const align::ModelCloud model = align::makeObjectModel(object, mesh);
  const align::AlignTarget target = align::makeTarget(cloud_, std::nullopt);
  const auto it = std::find_if(objects_.begin(), objects_.end(),
                               [](const SynthObjectData& o) { return o.gt.object == "025_mug"; });
  ASSERT_NE(it, objects_.end());
  const Eigen::Isometry3d& T_gt = it->gt.T_world_object;
  // The half turn about the vertical through the mug's centroid, then ICP: the twin that geometry
  // alone settles on.
  const Eigen::Vector3d centre = T_gt * model.centroid;
  Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
  turn.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  turn = Eigen::Translation3d(centre) * turn * Eigen::Translation3d(-centre);
  const align::PoseFit truth = align::refinePose(target, model, T_gt);
  const align::PoseFit twin = align::refinePose(target, model, turn * T_gt);
  ASSERT_GT(align::symmetricAdd(model, twin.T_world_object, T_gt), 0.005) << "the twin is another answer";
  for (const bool truth_first : {true, false}) {
    const std::vector<align::PoseFit> answers = truth_first ? std::vector{truth, twin} : std::vector{twin, truth};
    const align::ColorSettlement c = align::settleByColor(s, lib, mesh, target, model, answers, {});
    ASSERT_TRUE(c.settled) << c.note;
    EXPECT_EQ(c.winner, truth_first ? 0u : 1u) << c.note;
    EXPECT_LT(align::symmetricAdd(model, c.answer.pose.T_world_object, T_gt), 0.003) << c.note;
    std::printf("truth %s: %s\n", truth_first ? "first" : "second", c.note.c_str());
  }
}

}  // namespace
}  // namespace vklabel
