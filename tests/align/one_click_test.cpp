// 1-click with the library's symmetries, on a synthetic scene of cans, the bowl and boxes
// (vklabel synth, 320x240, 16 frames round the table, Kinect noise; the cloud is the frames
// back-projected with the ground-truth trajectory). Acceptance: objects declared symmetric (cans,
// the bowl) succeed by 1-click (with colour, as an RGB-D camera gives it); no 1-click answer is sure
// with an ADD (minimised over the declared symmetries) above 10 mm, with colour and without it
// (then near-symmetric twins the library does not declare, a box turned by 180 degrees or a can
// upside down, must leave it unsure).
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <random>

#include "core/align/cloud.h"
#include "core/align/color_refine.h"
#include "core/align/crop.h"
#include "core/align/one_click.h"
#include "core/align/views.h"
#include "core/eval/pose_errors.h"
#include "core/io/frame_source.h"
#include "core/io/trajectory_io.h"
#include "core/mesh/mesh_io.h"
#include "core/mesh/object_library.h"
#include "core/scene/scene.h"
#include "core/synth/synth.h"
#include "core/types/error.h"
#include "tests/support/align_test_util.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;

struct Placed {
  ObjectInstance gt;
  align::ModelCloud model;        // with the library's symmetries
  std::vector<uint32_t> visible;  // cloud points on the object's surface (within 2 mm)
};

bool declaredSymmetric(const std::string& name) { return name.find("_can") != std::string::npos || name == "024_bowl"; }

class OneClickSymmetry : public test::GpuTest {
 protected:
  static void SetUpTestSuite() {
    GpuTest::SetUpTestSuite();
    const fs::path models = test::dataPath("ycb-models");
    if (models.empty()) return;
    const fs::path dir = test::freshOutputDir("align-one-click");
    synth::SynthConfig c;
    c.models_dir = models.string();
    c.objects = {"002_master_chef_can", "005_tomato_soup_can", "007_tuna_fish_can", "024_bowl", "009_gelatin_box",
                 "061_foam_brick"};
    c.frames = 16;
    c.intrinsics = test::centredCamera(320, 240, 262.5);
    c.orbit_degrees = 330.0;
    c.seed = 3;
    synth::generate(*ctx_, c, dir.string());
    // The library a user would write: cans and the bowl turn freely about their axis (z through
    // the bounding box centre, the key's default).
    const scene::Scene s = scene::loadScene(dir.string());
    const mesh::ObjectLibrary generated = mesh::ObjectLibrary::load(scene::libraryPath(s));
    mesh::ObjectLibrary library;
    for (ObjectClass o : generated.objects()) {
      if (declaredSymmetric(o.name)) o.symmetry = Symmetry::Continuous;
      library.add(o);
    }
    library.save(scene::libraryPath(s));
    dir_ = dir;
    cloud_ = align::loadSceneCloud(s, {});
    table_ = s.T_world_table;
    const mesh::ObjectLibrary lib = mesh::ObjectLibrary::load(scene::libraryPath(s));
    for (const ObjectInstance& o : scene::loadObjects(s.path(s.files.objects))) {
      Placed p;
      p.gt = o;
      const Mesh m = mesh::loadMesh(o.mesh_path);
      p.model = align::makeObjectModel(lib.get(o.object), m);
      p.visible = align::cropNearModel(cloud_.positions, p.model, o.T_world_object, {.distance_m = 0.002});
      objects_.push_back(std::move(p));
    }
  }
  static void TearDownTestSuite() {
    objects_.clear();
    GpuTest::TearDownTestSuite();
  }
  void SetUp() override {
    if (objects_.empty()) GTEST_SKIP() << test::missingDataReason("ycb-models");
  }

  // ADD minimised over the object's declared symmetries, as BOP scores symmetric objects.
  static double add(const Placed& p, const Eigen::Isometry3d& T) {
    std::vector<Eigen::Vector3d> pts;
    for (size_t i = 0; i < p.model.samples.size(); i += 8) pts.push_back(p.model.samples[i].position.cast<double>());
    double best = 1e9;
    for (const Eigen::Isometry3d& S : eval::symmetryTransforms(p.model.symmetries))
      best = std::min(best, eval::add(T, p.gt.T_world_object * S, pts));
    return best;
  }

  static inline fs::path dir_;
  static inline align::SceneCloud cloud_;
  static inline std::optional<Eigen::Isometry3d> table_;
  static inline std::vector<Placed> objects_;
};

// One test, so that ctest's parallel processes do not each generate (and race on) the scene.
TEST_F(OneClickSymmetry, DeclaredSymmetricObjectsSucceedAndNoneIsSureAndWrong) {
  // The key's default axis must fit these scans, or the test would prove nothing.
  for (const Placed& p : objects_) {
    if (!declaredSymmetric(p.gt.object)) continue;
    ASSERT_EQ(p.model.symmetries.continuous.size(), 1u) << p.gt.object;
    const ObjectSymmetries& s = p.model.symmetries;
    Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
    turn.linear() = Eigen::AngleAxisd(1.0, s.continuous[0].axis.normalized()).toRotationMatrix();
    turn.translation() = s.continuous[0].offset - turn.linear() * s.continuous[0].offset;
    const align::SurfaceDistance d = align::surfaceDistance(p.model, Eigen::Isometry3d::Identity(), turn, 4);
    std::printf("%-20s turned 57 degrees about its axis: surface distance mean %.2f mm, p99 %.2f mm\n",
                p.gt.object.c_str(), d.mean_m * 1000, d.p99_m * 1000);
    EXPECT_LT(d.mean_m, 0.0015) << p.gt.object;  // the scans' noise and seams, not a wrong axis (cm)
  }

  // Near ties are settled by the outlines in the colour images as the command does
  // (settleByColor), on the scene without its placed objects, which would mask the windows.
  const fs::path bare = test::freshOutputDir("align-one-click-settle");
  fs::copy(dir_, bare, fs::copy_options::recursive);
  fs::remove(bare / "objects.yaml");
  const scene::Scene bare_scene = scene::loadScene(bare.string());
  const mesh::ObjectLibrary library = mesh::ObjectLibrary::load(scene::libraryPath(bare_scene));
  std::map<std::string, Mesh> meshes;
  for (const Placed& p : objects_) meshes[p.gt.object] = mesh::loadObjectMesh(library.get(p.gt.object));
  std::mt19937 rng(29);
  for (const bool colour : {true, false}) {
    align::AlignTarget target = align::makeTarget(cloud_, table_);
    if (!colour) target.colors.clear();  // a depth-only sensor: no colour term at all
    int symmetric_runs = 0, symmetric_ok = 0, sure = 0, runs = 0, ties = 0, settled = 0;
    for (const Placed& p : objects_) {
      for (int trial = 0; trial < 3; ++trial) {
        const uint32_t i = p.visible[std::uniform_int_distribution<size_t>(0, p.visible.size() - 1)(rng)];
        const align::OneClickResult r = align::alignOneClick(target, p.model, cloud_.positions[i].cast<double>());
        const double e = add(p, r.best.T_world_object);
        std::printf("%s %-20s 1-click: ADD %6.2f mm, score %.3f / %.3f %s %s\n", colour ? "colour" : "no colour",
                    p.gt.object.c_str(), e * 1000, r.best_score, r.runner_up_score, r.sure ? "sure" : "unsure:",
                    r.reason.c_str());
        ++runs;
        sure += r.sure;
        EXPECT_TRUE(!r.sure || e <= 0.010) << p.gt.object << ": sure and wrong, ADD " << e * 1000 << " mm";
        if (declaredSymmetric(p.gt.object)) ++symmetric_runs, symmetric_ok += r.sure && e <= 0.005;
        if (colour && !r.sure && !r.rivals.empty() && r.best.quality.passed) {
          const align::ColorSettlement c =
              align::settleByColor(bare_scene, library, meshes[p.gt.object], target, p.model, r.answers(), {});
          const double ec = add(p, c.answer.pose.T_world_object);
          std::printf("  settlement: %s%s\n", c.settled ? ("ADD " + std::to_string(ec * 1000) + " mm; ").c_str() : "",
                      c.note.c_str());
          ++ties;
          settled += c.settled;
          EXPECT_TRUE(!c.settled || ec <= 0.010) << p.gt.object << ": settled and wrong, ADD " << ec * 1000 << " mm";
        }
      }
    }
    std::printf("%s: %d of %d sure; declared symmetric: %d of %d sure and right; near ties settled by colour: "
                "%d of %d\n",
                colour ? "colour" : "no colour", sure, runs, symmetric_ok, symmetric_runs, settled, ties);
    // Without colour a can is unsure: upside down it has nearly the same shape, and the library
    // declares only the turn. With colour the foam brick's near ties include its true pose twice
    // in three clicks, which the outlines then settle.
    if (colour) {
      EXPECT_GE(symmetric_ok, 0.9 * symmetric_runs);
      EXPECT_GT(settled, 0) << "no near tie settled by the outlines";
    }
  }

  // The command passes the library's symmetry on: a can is stored by 1-click.
  const Placed& can = objects_[0];
  ASSERT_EQ(can.gt.object, "002_master_chef_can");
  const fs::path dir = test::freshOutputDir("align-one-click-cli");
  fs::copy(dir_, dir, fs::copy_options::recursive);
  fs::remove(dir / "objects.yaml");
  const Eigen::Vector3d click = cloud_.positions[can.visible[can.visible.size() / 2]].cast<double>();
  char arg[96];
  std::snprintf(arg, sizeof(arg), "%.6f,%.6f,%.6f", click.x(), click.y(), click.z());
  std::string out;
  ASSERT_EQ(test::runCommand(test::vklabelBinary() + " align " + dir.string() +
                                 " 1click --object 002_master_chef_can --click " + arg,
                             &out),
            0)
      << out;
  const scene::Scene s = scene::loadScene(dir.string());
  const std::vector<ObjectInstance> placed = scene::loadObjects(s.path(s.files.objects));
  ASSERT_EQ(placed.size(), 1u);
  EXPECT_LE(add(can, placed[0].T_world_object), 0.005) << out;
  EXPECT_NE(out.find("8 log frame(s) that see the click"), std::string::npos) << out;

  // 1-click's views are the frames that see the click: on this orbit a click on a box's side face
  // is hidden from the cameras behind the box, whose depth at the click's pixel is the far face.
  io::LogOptions log_options;
  log_options.camera_file = s.path(s.files.camera);
  const auto log = io::openLog(s.path(s.files.log), log_options);
  const std::string traj_path = s.path(s.files.trajectory);
  const Trajectory traj = io::readTrajectory(traj_path);
  ASSERT_EQ(traj.size(), log->size());
  const Eigen::Vector3d up = table_->linear().col(2);
  for (const Placed& p : objects_) {
    if (p.gt.object != "009_gelatin_box" && p.gt.object != "061_foam_brick") continue;
    // A side-face point (normal horizontal), well inside the face.
    const Eigen::Isometry3f T_ow = p.gt.T_world_object.inverse().cast<float>();
    std::optional<Eigen::Vector3d> c, n;
    for (size_t k = 0; k < p.visible.size() && !c; k += 7) {
      const Eigen::Vector3f q = T_ow * cloud_.positions[p.visible[k]];
      const int64_t j = p.model.index.nearest(q, 0.001f);
      if (j < 0) continue;
      const Eigen::Vector3d nw = p.gt.T_world_object.linear() * p.model.samples[size_t(j)].normal.cast<double>();
      if (std::abs(nw.dot(up)) > 0.1) continue;
      std::vector<uint32_t> near;  // every sample within 1 cm on the same face: not at an edge
      p.model.index.withinRadius(q, 0.01f, &near);
      bool inside = true;
      for (uint32_t i : near) inside = inside && p.model.samples[i].normal.dot(p.model.samples[size_t(j)].normal) > 0.9f;
      if (!inside) continue;
      c = cloud_.positions[p.visible[k]].cast<double>(), n = nw;
    }
    ASSERT_TRUE(c) << p.gt.object;
    const std::vector<size_t> seen = align::framesSeeing(*log, traj, traj_path, *c, {.max_frames = 16});
    size_t facing = 0;
    for (size_t f = 0; f < log->size(); ++f)
      facing += n->dot((traj.poses[f].T_world_camera.translation() - *c).normalized()) > 0;
    std::printf("%-20s side-face click seen by %zu frames, %zu of %zu face it\n", p.gt.object.c_str(), seen.size(),
                facing, log->size());
    EXPECT_GE(seen.size(), 2u) << p.gt.object;
    for (size_t f : seen)
      EXPECT_GT(n->dot((traj.poses[f].T_world_camera.translation() - *c).normalized()), 0.0)
          << p.gt.object << ": frame " << f << " sees the click from behind";
  }
  const align::SceneCloud views = align::clickViewCloud(*log, traj, traj_path, cloud_.positions[can.visible[0]].cast<double>(), 0.1);
  EXPECT_GE(views.viewpoints.size(), 2u);
  for (const Eigen::Vector3f& q : views.positions) ASSERT_LE((q - cloud_.positions[can.visible[0]]).norm(), 0.1f);

  // How the views join the cloud within the radius: holes only where the cloud has no surface (this
  // cloud is the frames themselves: hardly any), merge beside it, replace instead of it; beyond the
  // radius the cloud stays as it is in every case.
  const Eigen::Vector3f centre = cloud_.positions[can.visible[0]];
  const float radius = 0.1f;
  const auto split = [&](const align::SceneCloud& c) {
    std::pair<size_t, size_t> near_far{0, 0};
    for (const Eigen::Vector3f& q : c.positions) ++((q - centre).norm() <= radius ? near_far.first : near_far.second);
    return near_far;
  };
  const auto [near, far] = split(cloud_);
  std::map<align::ViewMerge, std::pair<size_t, size_t>> counts;
  for (const align::ViewMerge m : {align::ViewMerge::Holes, align::ViewMerge::Merge, align::ViewMerge::Replace}) {
    align::ClickViewOptions o;
    o.merge = m;
    size_t used = 0;
    const align::SceneCloud c = align::addClickViews(s, cloud_, centre.cast<double>(), radius, 0.003, o, &used);
    EXPECT_GE(used, 2u);
    EXPECT_EQ(c.viewpoints.size(), cloud_.viewpoints.size() + used);
    counts[m] = split(c);
    EXPECT_EQ(counts[m].second, far);
  }
  std::printf("views within %.0f cm: cloud %zu points; holes %zu, merge %zu, replace %zu\n", 100 * radius, near,
              counts[align::ViewMerge::Holes].first, counts[align::ViewMerge::Merge].first,
              counts[align::ViewMerge::Replace].first);
  EXPECT_GE(counts[align::ViewMerge::Holes].first, near);
  EXPECT_LT(counts[align::ViewMerge::Holes].first, near + near / 10);
  // merge = the cloud's own points + the views; replace = the views alone (the same frames each time)
  EXPECT_EQ(counts[align::ViewMerge::Merge].first, near + counts[align::ViewMerge::Replace].first);
  EXPECT_GT(counts[align::ViewMerge::Replace].first, near / 4);
  EXPECT_EQ(align::parseViewMerge("replace", "--views-merge"), align::ViewMerge::Replace);
  EXPECT_THROW(
      {
        try {
          align::parseViewMerge("frames", "--views-merge");
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("--views-merge: 'frames'"), std::string::npos) << e.what();
          throw;
        }
      },
      Error);
}

}  // namespace
}  // namespace vklabel
