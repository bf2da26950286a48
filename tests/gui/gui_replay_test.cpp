// vklabel-annotate end to end, under Xvfb with lavapipe: a replayed session on the synthetic
// alignment scene (tests/support/synth_scene.h) clicks the table, aligns two objects by 3 clicks
// and one by 1 click, saves, and reviews a frame. Clicks come from projecting ground-truth
// surface points through the views' cameras (the same layout and camera functions the GUI
// uses), checked visible with the CPU ray caster. Acceptance: every stored pose within 3 mm and
// 1 degree of the ground truth. A second test drags the gizmo of placed objects (see its
// comment). The replays' screenshots of the map, the mesh side view, the label review and the
// gizmo are compared with golden PNGs (tests/gui/golden/, at half resolution) with a
// per-pixel tolerance; on failure the actual and diff images go to <build>/test-output/golden-gui-*.
// Approval step after an intended change: VKLABEL_UPDATE_GOLDEN=1 build/tests/gui/vklabel_gui_tests,
// look at the PNGs, commit them.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <random>

#include "core/io/image_io.h"
#include "core/io/trajectory_io.h"
#include "core/mesh/object_library.h"
#include "core/scene/scene.h"
#include "gui/gizmo.h"
#include "gui/orbit_camera.h"
#include "gui/views.h"
#include "tests/support/align_test_util.h"
#include "tests/support/synth_scene.h"
#include "tests/support/raycast.h"
#include "tests/gui/golden_util.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;
constexpr int kWidth = 1280, kHeight = 800;

// A view's camera, where it is in the window, and the ground truth it sees (CPU ray caster).
struct CastView {
  gui::ViewCamera camera;
  gui::Rect rect;
  test::RaycastResult truth;
};

CastView castView(const gui::ViewCamera& camera, const gui::Rect& rect, std::vector<test::RaycastObject> objects_world) {
  for (auto& o : objects_world) o.T_camera_object = camera.T_world_camera.inverse() * o.T_camera_object;
  return {camera, rect, test::raycast(camera.K, objects_world)};
}

// Window pixel of a world point when it is inside the view (with a margin) and is the nearest
// surface there: ground-truth id `id` (0 = none of the objects) and depth within 3 mm.
std::optional<Eigen::Vector2i> visiblePixel(const CastView& v, const Eigen::Vector3d& world, uint16_t id) {
  Eigen::Vector2d px;
  if (!v.camera.project(world, &px)) return std::nullopt;
  const Eigen::Vector2i p(int(std::lround(px.x())), int(std::lround(px.y())));
  if (p.x() < 10 || p.y() < 10 || p.x() >= v.camera.K.width - 10 || p.y() >= v.camera.K.height - 10) return std::nullopt;
  if (v.truth.ids.at(p.x(), p.y()) != id) return std::nullopt;
  const double z = (v.camera.T_world_camera.inverse() * world).z();
  if (id != 0 && std::abs(v.truth.depth.at(p.x(), p.y()) - z) > 0.003) return std::nullopt;
  return Eigen::Vector2i(p.x() + v.rect.x, p.y() + v.rect.y);
}

using test::expectGolden;
using test::xvfbRun;

ImageRgb8 crop(const ImageRgb8& img, const gui::Rect& r) {
  ImageRgb8 out(r.width / 2, r.height / 2, 0);  // half resolution: box filter
  for (int v = 0; v < out.height; ++v)
    for (int u = 0; u < out.width; ++u)
      for (int c = 0; c < 3; ++c) {
        int s = 0;
        for (int dv = 0; dv < 2; ++dv)
          for (int du = 0; du < 2; ++du) s += img.at(r.x + 2 * u + du, r.y + 2 * v + dv, c);
        out.at(u, v, c) = uint8_t((s + 2) / 4);
      }
  return out;
}

// Runs vklabel-annotate on `scene` under Xvfb with the replay `events`, written to out/events.txt;
// screenshots go to out/shots, the log to out/log.txt. Returns the exit status; *log gets the output.
int runReplay(const std::string& xvfb, const fs::path& scene, const std::string& events, const fs::path& out,
              std::string* log) {
  { std::ofstream(out / "events.txt") << events; }
  const std::string cmd = xvfb + " -a -s \"-screen 0 " + std::to_string(kWidth) + "x" + std::to_string(kHeight) +
                          "x24\" " + VKLABEL_ANNOTATE_BINARY + " " + scene.string() + " --replay " +
                          (out / "events.txt").string() + " --screenshot-dir " + (out / "shots").string() +
                          " --validation --device '" + test::testDevice() + "'";
  const int rc = test::runCommand(cmd, log);
  { std::ofstream(out / "log.txt") << *log; }
  return rc;
}

// Replays under Xvfb on the synthetic alignment scene; without xvfb-run a failure under CI=true,
// else a skip.
class GuiReplay : public ::testing::Test {
 protected:
  void SetUp() override {
    xvfb_ = xvfbRun();
    if (xvfb_.empty()) {
      if (const char* ci = std::getenv("CI"); ci && *ci) FAIL() << "CI needs xvfb-run (Debian packages xvfb, xauth)";
      GTEST_SKIP() << "needs xvfb-run (Debian packages xvfb, xauth)";
    }
    VKLABEL_REQUIRE_DATA(models, "ycb-models");
    models_ = models;
  }
  std::string xvfb_;
  fs::path models_;
};

TEST_F(GuiReplay, FullSessionOnASyntheticScene) {
  const fs::path base = test::sharedAlignScene(models_);

  // The scene without its ground-truth objects and table frame (beside the original, so the
  // relative mesh paths hold).
  const fs::path dir = test::freshOutputDir("gui-replay-scene");
  fs::copy(base, dir, fs::copy_options::recursive);
  fs::remove(dir / "objects.yaml");
  scene::Scene s = scene::loadScene(dir.string());
  const Eigen::Isometry3d T_world_table = *s.T_world_table;
  s.T_world_table.reset();
  scene::saveScene(s);
  const auto gt = scene::loadObjects((base / "objects.yaml").string());
  const Trajectory traj = io::readTrajectory((base / "trajectory.txt").string());

  mesh::MeshCache meshes;
  std::vector<test::RaycastObject> world;  // ids 1..N in gt order
  for (size_t k = 0; k < gt.size(); ++k)
    world.push_back({meshes.get(gt[k].mesh_path).get(), gt[k].T_world_object, uint16_t(k + 1)});

  const gui::Layout full = gui::computeLayout(kWidth, kHeight, false), split = gui::computeLayout(kWidth, kHeight, true);
  const auto mapCamera = [&](const gui::Layout& l, int frame) {
    return gui::ViewCamera{gui::viewIntrinsics(l.map.width, l.map.height), traj.poses[frame].T_world_camera};
  };
  std::mt19937 rng(7);
  // Visible surface samples of object k in a map view.
  const auto visibleSamples = [&](size_t k, const CastView& view, std::vector<uint32_t>* out,
                                  std::vector<Eigen::Vector2i>* pixels, const align::ModelCloud& model) {
    for (uint32_t i = 0; i < model.samples.size(); i += 3) {
      const Eigen::Vector3d w = gt[k].T_world_object * model.samples[i].position.cast<double>();
      if (auto p = visiblePixel(view, w, uint16_t(k + 1))) out->push_back(i), pixels->push_back(*p);
    }
  };

  const std::vector<std::string> three_click = {"003_cracker_box", "004_sugar_box"};
  const std::string one_click = "006_mustard_bottle";
  const auto index = [&](const std::string& name) {
    for (size_t k = 0; k < gt.size(); ++k)
      if (gt[k].object == name) return k;
    ADD_FAILURE() << name << " not in the scene";
    return size_t(0);
  };
  std::map<std::string, align::ModelCloud> models_by_name;
  for (const std::string& n : {three_click[0], three_click[1], one_click})
    models_by_name.emplace(n, align::makeModelCloud(*meshes.get(gt[index(n)].mesh_path)));

  // For each object, the log frame whose camera (in the view it is clicked in) shows it best.
  const auto bestFrame = [&](const std::string& name, const gui::Layout& l) {
    int frame = -1;
    size_t best = 0;
    for (int f = 0; f < int(traj.size()); ++f) {
      std::vector<uint32_t> v;
      std::vector<Eigen::Vector2i> p;
      visibleSamples(index(name), castView(mapCamera(l, f), l.map, world), &v, &p, models_by_name.at(name));
      if (v.size() > best) best = v.size(), frame = f;
    }
    EXPECT_GT(best, 30u) << "no frame shows " << name;
    std::printf("%s: log frame %d (%zu visible samples)\n", name.c_str(), frame, best);
    return std::max(frame, 0);
  };
  const int table_frame = bestFrame(three_click[0], full);
  std::ostringstream events;
  events << "size " << kWidth << " " << kHeight << "\ncamera frame " << table_frame << "\nwait 1\n";
  // Table: a table point away from every object, not hidden by one.
  {
    bool found = false;
    const CastView table_view = castView(mapCamera(full, table_frame), full.map, world);
    for (int t = 0; t < 2000 && !found; ++t) {
      std::uniform_real_distribution<double> u(-0.3, 0.3);
      const Eigen::Vector3d w = T_world_table * Eigen::Vector3d(u(rng), u(rng), 0.0);
      bool clear = true;
      for (const auto& o : gt) clear = clear && (o.T_world_object.translation() - w).head<2>().norm() > 0.15;
      if (!clear) continue;
      const auto p = visiblePixel(table_view, w, 0);
      if (!p) continue;
      events << "key T\nclick " << p->x() << " " << p->y() << "\n";
      found = true;
    }
    ASSERT_TRUE(found) << "no table point to click";
  }
  events << "screenshot map-table\n";
  // Two objects by 3 clicks: 3 spread visible points in the map, the same 3 in the mesh view.
  for (size_t n = 0; n < three_click.size(); ++n) {
    const std::string& name = three_click[n];
    const size_t k = index(name);
    const align::ModelCloud& model = models_by_name.at(name);
    std::vector<uint32_t> vis;
    std::vector<Eigen::Vector2i> map_px;
    const int frame = bestFrame(name, split);
    visibleSamples(k, castView(mapCamera(split, frame), split.map, world), &vis, &map_px, model);
    // ... and visible in the mesh side view.
    const gui::OrbitCamera mc = gui::meshViewCamera(model);
    const gui::ViewCamera mesh_cam{gui::viewIntrinsics(split.mesh.width, split.mesh.height), mc.T_world_camera};
    const CastView mesh_view = castView(mesh_cam, split.mesh, {{world[k].mesh, Eigen::Isometry3d::Identity(), 1}});
    std::vector<uint32_t> both;
    std::map<uint32_t, std::pair<Eigen::Vector2i, Eigen::Vector2i>> px;
    for (size_t j = 0; j < vis.size(); ++j)
      if (auto p = visiblePixel(mesh_view, model.samples[vis[j]].position.cast<double>(), 1)) {
        both.push_back(vis[j]);
        px[vis[j]] = {map_px[j], *p};
      }
    ASSERT_GE(both.size(), 10u) << name << ": too few points visible in both views";
    // The most spread triple of candidates, as a person would click.
    std::vector<uint32_t> pick;
    double best_area = -1;
    std::uniform_int_distribution<size_t> any(0, both.size() - 1);
    for (int t = 0; t < 400; ++t) {
      const std::vector<uint32_t> c = {both[any(rng)], both[any(rng)], both[any(rng)]};
      const Eigen::Vector3f a = model.samples[c[0]].position, b = model.samples[c[1]].position,
                            d = model.samples[c[2]].position;
      const double area = (b - a).cross(d - a).norm();
      if (area > best_area) best_area = area, pick = c;
    }
    events << "camera frame " << frame << "\nobject " << name << "\nkey 3\n";
    for (uint32_t i : pick) events << "click " << px[i].first.x() << " " << px[i].first.y() << "\n";
    for (uint32_t i : pick) events << "click " << px[i].second.x() << " " << px[i].second.y() << "\n";
    events << "wait 1\n";
    if (n == 0) events << "screenshot mesh-view\n";
    events << "key Enter\n";
  }
  // One object by 1 click: a visible point near the middle of its visible surface.
  int review_frame = 0;
  {
    const size_t k = index(one_click);
    std::vector<uint32_t> vis;
    std::vector<Eigen::Vector2i> px;
    review_frame = bestFrame(one_click, full);
    visibleSamples(k, castView(mapCamera(full, review_frame), full.map, world), &vis, &px, models_by_name.at(one_click));
    ASSERT_FALSE(vis.empty());
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : px) mean += p.cast<double>();
    mean /= double(px.size());
    size_t c = 0;
    for (size_t j = 0; j < px.size(); ++j)
      if ((px[j].cast<double>() - mean).norm() < (px[c].cast<double>() - mean).norm()) c = j;
    events << "camera frame " << review_frame << "\nobject " << one_click << "\nkey 1\nclick " << px[c].x() << " " << px[c].y() << "\nwait 1\nkey Enter\n";
  }
  events << "key S\nwait 1\nscreenshot map\nkey H\nwait 1\nscreenshot help\nkey H\nkey V\nframe " << review_frame << "\nwait 1\nscreenshot review\nquit\n";

  const fs::path out = test::freshOutputDir("gui-replay");
  std::string log;
  ASSERT_EQ(runReplay(xvfb_, dir, events.str(), out, &log), 0) << log;

  // The objects file: three objects, poses within 3 mm / 1 degree of the ground truth.
  const auto placed = scene::loadObjects((dir / "objects.yaml").string());
  ASSERT_EQ(placed.size(), 3u) << log;
  for (const auto& p : placed) {
    const auto& truth = gt[index(p.object)];
    const test::PoseError e = test::poseError(p.T_world_object, truth.T_world_object);
    std::printf("%-20s %s: %.2f mm %.3f deg\n", p.object.c_str(), p.fit ? p.fit->method.c_str() : "-",
                e.translation_m * 1000, e.rotation_deg);
    EXPECT_LE(e.translation_m, 0.003) << p.object;
    EXPECT_LE(e.rotation_deg, 1.0) << p.object;
  }
  const scene::Scene after = scene::loadScene(dir.string());
  ASSERT_TRUE(after.T_world_table);
  EXPECT_GT(after.T_world_table->linear().col(2).dot(T_world_table.linear().col(2)), std::cos(M_PI / 180));

  // Golden screenshots of the views (the panel's text holds run-dependent numbers).
  const auto shot = [&](const std::string& name) { return io::readPngRgb8((out / "shots" / (name + ".png")).string()); };
  expectGolden(crop(shot("map"), full.map), "map", 24, 0.01);
  expectGolden(crop(shot("mesh-view"), split.mesh), "mesh-view", 24, 0.01);
  expectGolden(crop(shot("review"), full.review), "review", 24, 0.01);
}

// The gizmo, on the scene with its ground-truth objects and table frame: a replay selects objects
// and drags their gizmo (press, move, release at pixels from the view camera and gui::makeGizmo,
// where the GUI draws it). Acceptance, from the objects file: an arrow drag moves the object along
// the table axis so that the grabbed point ends under the release pixel (0.05 px); a ring drag
// turns it by the angle between the ring points under press and release (0.05 degrees) about the
// table normal through its centroid; a drag undone with U leaves the object as it was. A second
// replay re-runs ICP (I) on an object moved 1 cm: back within 3 mm and 1 degree of the truth.
TEST_F(GuiReplay, GizmoMovesTurnsAndIcpRefinesTheSelectedObject) {
  const fs::path base = test::sharedAlignScene(models_);
  const fs::path dir = test::freshOutputDir("gui-gizmo-scene");
  fs::copy(base, dir, fs::copy_options::recursive);
  const scene::Scene sc = scene::loadScene(dir.string());
  const Eigen::Isometry3d T_world_table = *sc.T_world_table;
  const auto gt = scene::loadObjects(sc.path(sc.files.objects));
  const Trajectory traj = io::readTrajectory(sc.path(sc.files.trajectory));
  const mesh::ObjectLibrary library = mesh::ObjectLibrary::load(sc.path(sc.files.library));
  mesh::MeshCache meshes;
  const gui::Layout full = gui::computeLayout(kWidth, kHeight, false);
  const Eigen::Matrix3d axes = T_world_table.linear();

  struct Case {
    std::string object;
    int instance = 0, frame = 0;
    Eigen::Isometry3d T_before;
    Eigen::Vector3d centroid;  // world, before
    gui::ViewCamera camera;
    gui::Gizmo gizmo;
  };
  // The object's gizmo seen from the log frame that shows its centroid nearest the view centre.
  const auto prepare = [&](const std::string& name) {
    Case c;
    c.object = name;
    for (const auto& o : gt)
      if (o.object == name) c.instance = o.instance_id, c.T_before = o.T_world_object;
    EXPECT_NE(c.instance, 0) << name;
    c.centroid = c.T_before * align::makeModelCloud(*meshes.get(library.get(name).mesh_path)).centroid;
    double best = 1e9;
    for (int f = 0; f < int(traj.size()); ++f) {
      const gui::ViewCamera cam{gui::viewIntrinsics(full.map.width, full.map.height), traj.poses[f].T_world_camera};
      Eigen::Vector2d px;
      if (!cam.project(c.centroid, &px)) continue;
      const double d = (px - Eigen::Vector2d(cam.K.cx, cam.K.cy)).norm();
      if (d < best) best = d, c.frame = f, c.camera = cam;
    }
    c.gizmo = gui::makeGizmo(c.centroid, axes, c.camera);
    return c;
  };
  const auto pixel = [](const gui::ViewCamera& cam, const Eigen::Vector3d& w) {
    Eigen::Vector2d p;
    EXPECT_TRUE(cam.project(w, &p));
    return p;
  };
  std::ostringstream events;
  events.precision(10);
  events << "size " << kWidth << " " << kHeight << "\n";
  // A drag in the map view (full layout: view pixels are window pixels), in three moves.
  const auto drag = [&](const Case& c, const gui::GizmoHandle& h, const Eigen::Vector2d& from,
                        const Eigen::Vector2d& to) {
    const auto hit = gui::hitGizmo(c.gizmo, c.camera, from);
    EXPECT_TRUE(hit && *hit == h) << c.object << ": the press does not grab the intended handle";
    events << "camera frame " << c.frame << "\nselect " << c.instance << "\nwait 1\npress " << from.x() << " "
           << from.y() << "\n";
    for (double t : {0.3, 0.7, 1.0}) {
      const Eigen::Vector2d p = from + t * (to - from);
      events << "move " << p.x() << " " << p.y() << "\n";
    }
    events << "release " << to.x() << " " << to.y() << "\n";
  };
  // An arrow grab where nothing else is drawn within the grab distance.
  const auto arrowGrab = [&](const Case& c, int axis) {
    for (double f : {0.6, 0.7, 0.5, 0.9, 0.4}) {
      const Eigen::Vector3d w = c.gizmo.centre + f * c.gizmo.arrow_m * axes.col(axis);
      const auto hit = gui::hitGizmo(c.gizmo, c.camera, pixel(c.camera, w));
      if (hit && *hit == gui::GizmoHandle{gui::GizmoHandle::Move, axis}) return w;
    }
    ADD_FAILURE() << c.object << ": no clear grab on arrow " << axis;
    return c.gizmo.centre;
  };

  // Moved along the table's x by what the cursor's travel along the arrow gives (about 2 cm).
  const Case moved = prepare("006_mustard_bottle");
  const Eigen::Vector3d grab_move = arrowGrab(moved, 0);
  const Eigen::Vector2d move_from = pixel(moved.camera, grab_move),
                        move_to = pixel(moved.camera, grab_move + 0.02 * axes.col(0));
  drag(moved, {gui::GizmoHandle::Move, 0}, move_from, move_to);
  // Turned 25 degrees about the table normal: from a ring point clear of the arrows.
  const Case turned = prepare("021_bleach_cleanser");
  const auto ringPoint = [&](const Case& c, double angle) {
    return c.gizmo.centre + c.gizmo.ring_m * (std::cos(angle) * axes.col(0) + std::sin(angle) * axes.col(1));
  };
  double ring_from = 0;
  for (double deg : {45.0, 135.0, 225.0, 315.0, 70.0, 160.0, 250.0, 340.0}) {
    const Eigen::Vector2d px = pixel(turned.camera, ringPoint(turned, deg * M_PI / 180));
    const auto hit = gui::hitGizmo(turned.gizmo, turned.camera, px);
    if (hit && *hit == gui::GizmoHandle{gui::GizmoHandle::Turn, 2}) {
      ring_from = deg * M_PI / 180;
      break;
    }
  }
  const double turn = 25.0 * M_PI / 180;
  drag(turned, {gui::GizmoHandle::Turn, 2}, pixel(turned.camera, ringPoint(turned, ring_from)),
       pixel(turned.camera, ringPoint(turned, ring_from + turn)));
  // Moved 1 cm along the table's y, for ICP in the second replay; shown with its gizmo.
  const Case refined = prepare("003_cracker_box");
  const Eigen::Vector3d grab_refined = arrowGrab(refined, 1);
  drag(refined, {gui::GizmoHandle::Move, 1}, pixel(refined.camera, grab_refined),
       pixel(refined.camera, grab_refined + 0.01 * axes.col(1)));
  events << "wait 1\nscreenshot gizmo\n";
  // Moved, then undone.
  const Case undone = prepare("004_sugar_box");
  const Eigen::Vector3d grab_undone = arrowGrab(undone, 0);
  drag(undone, {gui::GizmoHandle::Move, 0}, pixel(undone.camera, grab_undone),
       pixel(undone.camera, grab_undone - 0.015 * axes.col(0)));
  events << "key U\nquit\n";

  const fs::path out = test::freshOutputDir("gui-gizmo");
  std::string log;
  ASSERT_EQ(runReplay(xvfb_, dir, events.str(), out, &log), 0) << log;
  const auto placed = [&](int instance) {
    for (const auto& o : scene::loadObjects((dir / "objects.yaml").string()))
      if (o.instance_id == instance) return o;
    ADD_FAILURE() << "instance " << instance << " missing";
    return ObjectInstance{};
  };
  {
    const ObjectInstance p = placed(moved.instance);
    const Eigen::Isometry3d M = p.T_world_object * moved.T_before.inverse();
    EXPECT_LT(Eigen::AngleAxisd(M.linear()).angle(), 1e-6);
    EXPECT_LT(M.translation().cross(axes.col(0)).norm(), 1e-6) << "not along the table's x";
    EXPECT_LT((pixel(moved.camera, M * grab_move) - move_to).norm(), 0.05);
    EXPECT_NEAR(M.translation().norm(), 0.02, 1e-3);
    EXPECT_FALSE(p.fit) << "a moved object keeps the fit of its old pose";
    std::printf("arrow drag: moved %.2f mm\n", M.translation().norm() * 1000);
  }
  {
    const Eigen::Isometry3d M = placed(turned.instance).T_world_object * turned.T_before.inverse();
    const Eigen::AngleAxisd r(M.linear());
    EXPECT_NEAR(r.angle() * r.axis().dot(axes.col(2)), turn, 0.05 * M_PI / 180);
    EXPECT_LT((M * turned.centroid - turned.centroid).norm(), 1e-6) << "the centroid moved";
    std::printf("ring drag: turned %.3f deg\n", r.angle() * 180 / M_PI);
  }
  const Eigen::Isometry3d refined_moved = placed(refined.instance).T_world_object;
  EXPECT_NEAR(test::poseError(refined_moved, refined.T_before).translation_m, 0.01, 1e-3);
  EXPECT_TRUE(placed(undone.instance).T_world_object.isApprox(undone.T_before, 1e-12)) << "U did not undo";
  expectGolden(crop(io::readPngRgb8((out / "shots" / "gizmo.png").string()), full.map), "gizmo", 24, 0.01);

  // ICP from the moved pose.
  const fs::path out2 = test::freshOutputDir("gui-gizmo-icp");
  ASSERT_EQ(runReplay(xvfb_, dir, "select " + std::to_string(refined.instance) + "\nkey I\nquit\n", out2, &log), 0)
      << log;
  const ObjectInstance p = placed(refined.instance);
  const test::PoseError e = test::poseError(p.T_world_object, refined.T_before);
  std::printf("ICP after a 10 mm gizmo move: %.2f mm %.3f deg from the truth\n", e.translation_m * 1000,
              e.rotation_deg);
  EXPECT_LE(e.translation_m, 0.003);
  EXPECT_LE(e.rotation_deg, 1.0);
  ASSERT_TRUE(p.fit);
  EXPECT_EQ(p.fit->method, "ICP");
}

}  // namespace
}  // namespace vklabel
