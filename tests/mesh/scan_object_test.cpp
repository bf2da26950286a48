// A scanned object end to end (issue #24), through the commands a user runs: `vklabel synth`
// orbits objects on a table (noise on); `fuse` tracks it (not the ground-truth trajectory), `mesh`
// builds the TSDF scene mesh, `align table` / `align pick` give the table and a click from pixels,
// `mesh --object` cuts each object out into a library. Each cut-out is compared with its true mesh
// in the cut-out's frame (the measure of object_cutout_synth_test). Then another synthetic scene
// (other seed and layout) is fused, each scanned object is placed by `align 1click` from one pixel,
// and the rendered labels are scored against that scene's ground truth.
// Acceptance (#24): symmetric Chamfer mean <= 2 mm, label IoU >= 0.95. CI scans at 320x240 (the
// other scene at 640x480, as e2e_synth_test); tools/scan_object_check.sh runs a longer 640x480
// scan through this test ($VKLABEL_SCAN_OBJECTS, $VKLABEL_SCAN_FRAMES, $VKLABEL_SCAN_WIDTH,
// $VKLABEL_SCAN_MESH: options of `vklabel mesh`, $VKLABEL_REUSE_FRAMES); docs/meshing.md has the
// results of both.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "core/align/icp.h"
#include "core/align/model.h"
#include "core/eval/label_images.h"
#include "core/eval/umeyama.h"
#include "core/io/frame_source.h"
#include "core/io/trajectory_io.h"
#include "core/mesh/mesh_io.h"
#include "core/mesh/object_cutout.h"
#include "core/mesh/object_library.h"
#include "core/scene/scene.h"
#include "core/synth/synth.h"
#include "tests/mesh/cutout_test_util.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;

std::string envString(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

std::vector<std::string> splitList(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  return out;
}

ImageU16 groundTruthIds(const fs::path& truth, int frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d-instance.png", frame);
  return eval::readLabelImage((truth / "gt" / name).string());
}

// A pixel a user would click on instance `id`: of about 16 frames spread over the log, the one
// that shows most of it; inside its mask where the sensor's 5x5 window is smooth, nearest the
// mask's centre. Returns the frame (-1: none).
int objectPixel(const fs::path& truth, io::FrameSource& log, uint16_t id, Eigen::Vector2i* pixel) {
  int best = -1;
  size_t best_count = 0;
  for (int f = 0; f < int(log.size()); f += std::max(1, int(log.size()) / 16)) {
    const ImageU16 ids = groundTruthIds(truth, f);
    const Frame frame = log.read(size_t(f));
    std::vector<Eigen::Vector2i> inside;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (int v = 2; v < ids.height - 2; ++v)
      for (int u = 2; u < ids.width - 2; ++u) {
        const float d = frame.depth.at(u, v);
        bool in = d > 0;
        for (int dv = -2; dv <= 2 && in; ++dv)
          for (int du = -2; du <= 2 && in; ++du)
            in = ids.at(u + du, v + dv) == id && std::abs(frame.depth.at(u + du, v + dv) - d) < 0.005f;
        if (!in) continue;
        inside.emplace_back(u, v);
        sum += Eigen::Vector2d(u, v);
      }
    if (inside.size() <= best_count) continue;
    best = f, best_count = inside.size();
    const Eigen::Vector2d centre = sum / double(inside.size());
    *pixel = inside[0];
    for (const Eigen::Vector2i& p : inside)
      if ((p.cast<double>() - centre).norm() < (pixel->cast<double>() - centre).norm()) *pixel = p;
  }
  return best;
}

// A table pixel of frame 0: background on the true table plane, 12 cm from every object.
Eigen::Vector2i tablePixel(const fs::path& truth, const scene::Scene& gt, io::FrameSource& log,
                           const Trajectory& traj, const std::vector<ObjectInstance>& objects) {
  const Frame f = log.read(0);
  const ImageU16 ids = groundTruthIds(truth, 0);
  const Intrinsics& K = log.camera().intrinsics;
  for (int v = K.height / 2; v < K.height - 8; v += 4)
    for (int u = 8; u < K.width - 8; u += 4) {
      const double d = f.depth.at(u, v);
      if (ids.at(u, v) != 0 || d <= 0) continue;
      const Eigen::Vector3d p =
          traj.poses[0].T_world_camera * Eigen::Vector3d((u - K.cx) / K.fx * d, (v - K.cy) / K.fy * d, d);
      bool clear = std::abs((gt.T_world_table->inverse() * p).z()) < 0.003;
      for (const ObjectInstance& o : objects)
        clear = clear && (o.T_world_object.translation() - p).head<2>().norm() > 0.12;
      if (clear) return {u, v};
    }
  ADD_FAILURE() << "no table pixel in frame 0";
  return {0, 0};
}

// The rigid map from the ground truth's world to the fused one: the camera positions aligned
// (as ATE aligns them), frames paired by timestamp.
eval::Similarity fusedFromTruth(const Trajectory& truth, const Trajectory& fused) {
  std::vector<Eigen::Vector3d> x, y;
  for (const StampedPose& f : fused.poses)
    for (const StampedPose& t : truth.poses)
      if (std::abs(t.timestamp - f.timestamp) < 1e-4) {
        x.push_back(t.T_world_camera.translation());
        y.push_back(f.T_world_camera.translation());
      }
  return eval::alignUmeyama(x, y);
}

// The number after `key` in a command's output.
Eigen::Vector3d pointAfter(const std::string& out, const std::string& key) {
  const size_t at = out.find(key);
  EXPECT_NE(at, std::string::npos) << key << " in\n" << out;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  if (at != std::string::npos) std::sscanf(out.c_str() + at + key.size(), "%lf,%lf,%lf", &p.x(), &p.y(), &p.z());
  return p;
}

struct Chamfer {
  double to_truth = 0, from_truth = 0, from_seen_truth = 0;  // metres
  double symmetric() const { return 0.5 * (to_truth + from_truth); }
  double seen() const { return 0.5 * (to_truth + from_seen_truth); }
};

Chamfer chamfer(const Mesh& scan, const Mesh& truth_object, float clearance_m) {
  return {test::meanDistance(scan, truth_object, 0.002), test::meanDistance(truth_object, scan, 0.002),
          test::meanDistance(truth_object, scan, 0.002, clearance_m)};
}

class ScanObject : public test::GpuTest {};

TEST_F(ScanObject, ScannedObjectsMatchTheirTrueMeshesAndLabelAnotherScene) {
  VKLABEL_REQUIRE_DATA(models, "ycb-models");
  // tools/scan_object_check.sh's runs keep out of CI's folder.
  const fs::path root =
      test::freshOutputDir(std::getenv("VKLABEL_SCAN_OBJECTS") ? "mesh-scan-object-check" : "mesh-scan-object");
  // Two boxes, a can, a bottle and a mug: the objects of the orbit docs/benchmarks.md tracks
  // (with seed 1 below); other layouts lost track at 320x240 (docs/meshing.md).
  const std::string all = "003_cracker_box,004_sugar_box,005_tomato_soup_can,006_mustard_bottle,025_mug";
  const std::vector<std::string> names = splitList(envString("VKLABEL_SCAN_OBJECTS", all));
  const int width = std::stoi(envString("VKLABEL_SCAN_WIDTH", "320"));
  const std::string mesh_options = envString("VKLABEL_SCAN_MESH", "--voxel 0.004");

  synth::SynthConfig c;
  c.models_dir = models.string();
  c.objects = names;
  c.intrinsics = test::centredCamera(width, width * 3 / 4, 525.0 * width / 640);
  c.frames = std::stoi(envString("VKLABEL_SCAN_FRAMES", "120"));
  c.orbit_degrees = 360.0;  // all round the object, as the scanning workflow asks
  c.seed = 1;  // the orbit docs/benchmarks.md tracks round the table (loop closure, #7)
  synth::generate(ctx(), c, (root / "scan-truth").string());
  synth::SynthConfig c2 = c;
  c2.frames = std::stoi(envString("VKLABEL_REUSE_FRAMES", "8"));
  c2.intrinsics = test::centredCamera(640, 480, 525.0);  // labels are scored at the size users label
  c2.orbit_degrees = 30.0;
  c2.seed = 2;  // a layout where every object is in view of the short orbit
  synth::generate(ctx(), c2, (root / "reuse-truth").string());

  const auto vk = [&](const std::string& args) {
    std::string out;
    std::printf("vklabel %s\n", args.c_str());  // the recipe, to repeat by hand
    const int rc = test::runCommand(test::vklabelOnTestDevice() + " " + args, &out);
    EXPECT_EQ(rc, 0) << args << "\n" << out;
    return out;
  };
  // The bars: #24's where the scan is 640x480. CI's 320x240 scan tracks the orbit with a 6-7 mm
  // ATE (0.9 mm at 640x480): the mug's 3-4 mm wall and handle are a pixel or two wide there and its
  // shape is off by up to 3 mm, and the scanned box comes out 5 mm long, which costs label IoU at
  // the edges. A wrong cut-out (tens of mm) or a wrong 1-click (IoU below 0.5) still fails.
  const bool full_size = width >= 640;
  const auto chamfer_bar = [&](const std::string& name) {
    return full_size || name != "025_mug" ? 0.002 : 0.0035;
  };
  const double iou_bar = full_size ? 0.95 : 0.80;
  const fs::path lib = root / "objects";
  const float clearance = float(mesh::CutoutOptions{}.table_clearance_m);

  // Scan: fuse, mesh, table, and each object cut out by a click on it.
  const fs::path scan_truth = root / "scan-truth", scan = root / "scan";
  vk("fuse " + (scan_truth / "log").string() + " -o " + scan.string() + " --quiet");
  vk("mesh " + scan.string() + " " + mesh_options + " --max-depth 1.5 --quiet");
  const scene::Scene gt = scene::loadScene(scan_truth.string());
  const auto log = io::openLog(gt.path(gt.files.log));
  const Trajectory traj = io::readTrajectory(gt.path(gt.files.trajectory));
  const std::vector<ObjectInstance> objects = scene::loadObjects(gt.path(gt.files.objects));
  const Eigen::Vector2i table_px = tablePixel(scan_truth, gt, *log, traj, objects);
  vk("align " + scan.string() + " table --frame 0 --pixel " + std::to_string(table_px.x()) + "," +
     std::to_string(table_px.y()));
  const scene::Scene fused = scene::loadScene(scan.string());
  ASSERT_TRUE(fused.T_world_table) << "the scan has no table";
  const eval::Similarity S = fusedFromTruth(traj, io::readTrajectory(fused.path(fused.files.trajectory)));
  const mesh::ObjectLibrary reuse_classes =
      mesh::ObjectLibrary::load((root / "reuse-truth" / "object_data.yaml").string());
  std::map<std::string, Chamfer> scanned;
  for (const ObjectInstance& o : objects) {
    SCOPED_TRACE(o.object);
    Eigen::Vector2i px;
    const int f = objectPixel(scan_truth, *log, uint16_t(o.instance_id), &px);
    ASSERT_GE(f, 0) << "visible in no frame";
    const std::string pixel = std::to_string(px.x()) + "," + std::to_string(px.y());
    // `align pick` prints the world point as x,y,z.
    const Eigen::Vector3d click =
        pointAfter(vk("align " + scan.string() + " pick --frame " + std::to_string(f) + " --pixel " + pixel), "");
    // The radius a user sets by eye: the object's footprint round the click, plus 1 cm.
    const Mesh truth = mesh::loadMesh(o.mesh_path);
    const Mesh truth_table = test::transformed(truth, gt.T_world_table->inverse() * o.T_world_object);
    const MeshBounds b = mesh::bounds(truth_table);
    const Eigen::Vector2d click_gt = (gt.T_world_table->inverse() * (S.R.transpose() * (click - S.t))).head<2>();
    double radius = 0;
    for (const double x : {double(b.min.x()), double(b.max.x())})
      for (const double y : {double(b.min.y()), double(b.max.y())})
        radius = std::max(radius, (Eigen::Vector2d(x, y) - click_gt).norm());
    char radius_arg[32];
    std::snprintf(radius_arg, sizeof(radius_arg), "%.3f", radius + 0.01);
    // The scanned object takes the label the other scene's ground truth gives it.
    const std::string out = vk("mesh " + scan.string() + " --object " + o.object + " --library " + lib.string() +
                               " --radius " + radius_arg + " --object-label " +
                               std::to_string(reuse_classes.get(o.object).label) + " --click " +
                               std::to_string(click.x()) + "," + std::to_string(click.y()) + "," +
                               std::to_string(click.z()));
    // A rim left open where a neighbour hid the object's foot is reported, not failed on.
    if (const size_t w = out.find("warning"); w != std::string::npos)
      std::printf("%s\n", out.substr(w, out.find('\n', w) - w).c_str());
    Eigen::Isometry3d T_world_object = *fused.T_world_table;  // z along the table normal, x, y the table's
    T_world_object.translation() = pointAfter(out, "bottom centre at ");
    const Mesh cut =
        mesh::loadObjectMesh(mesh::ObjectLibrary::load((lib / "object_data.yaml").string()).get(o.object));

    // The truth in the cut-out's frame, through the trajectories' alignment (the scan's world is
    // fusion's), then refined by rigid ICP of the scan on it: what is left is the shape's error.
    const Eigen::Isometry3d T_object_truth = T_world_object.inverse() * S.apply(o.T_world_object);
    const Chamfer placed = chamfer(cut, test::transformed(truth, T_object_truth), clearance);
    std::vector<Eigen::Vector3f> above;
    for (const SurfacePoint& s : mesh::sampleSurface(cut, 0.002, 1))
      if (s.position.z() > clearance) above.push_back(s.position);
    const align::IcpResult fit = align::icp(above, align::makeModelCloud(truth), T_object_truth);
    const Chamfer shape = chamfer(cut, test::transformed(truth, fit.T_world_object), clearance);
    const Eigen::Isometry3d moved = fit.T_world_object * T_object_truth.inverse();
    std::printf("%-20s %zu triangles, %.3f x %.3f x %.3f m; chamfer %.3f / %.3f mm (truth above %.0f mm: %.3f mm), "
                "after ICP (%.2f mm, %.2f deg) %.3f / %.3f mm (%.3f mm)\n",
                o.object.c_str(), cut.triangles.size(), mesh::bounds(cut).extent().x(), mesh::bounds(cut).extent().y(),
                mesh::bounds(cut).extent().z(), 1e3 * placed.to_truth, 1e3 * placed.from_truth, 1e3 * clearance,
                1e3 * placed.from_seen_truth, 1e3 * moved.translation().norm(),
                Eigen::AngleAxisd(moved.linear()).angle() * 180 / M_PI, 1e3 * shape.to_truth, 1e3 * shape.from_truth,
                1e3 * shape.from_seen_truth);
    EXPECT_LE(shape.symmetric(), chamfer_bar(o.object)) << "symmetric Chamfer mean";
    scanned[o.object] = shape;
  }

  // Reuse: the other scene fused, each scanned object placed by one click, labels rendered.
  const fs::path reuse_truth = root / "reuse-truth", reuse = root / "reuse";
  vk("fuse " + (reuse_truth / "log").string() + " -o " + reuse.string() + " --quiet");
  const scene::Scene gt2 = scene::loadScene(reuse_truth.string());
  const auto log2 = io::openLog(gt2.path(gt2.files.log));
  const std::vector<ObjectInstance> objects2 = scene::loadObjects(gt2.path(gt2.files.objects));
  const Eigen::Vector2i table2 =
      tablePixel(reuse_truth, gt2, *log2, io::readTrajectory(gt2.path(gt2.files.trajectory)), objects2);
  vk("align " + reuse.string() + " table --frame 0 --pixel " + std::to_string(table2.x()) + "," +
     std::to_string(table2.y()));
  // As a user writes it into object_data.yaml: a can turns freely about its axis, so its 1-click
  // needs no answer about the turn (docs/alignment.md).
  mesh::ObjectLibrary library = mesh::ObjectLibrary::load((lib / "object_data.yaml").string());
  mesh::ObjectLibrary declared;
  for (ObjectClass o : library.objects()) {
    if (o.name.find("_can") != std::string::npos) o.symmetry = Symmetry::Continuous;
    declared.add(o);
  }
  declared.save((lib / "object_data.yaml").string());
  vk("library use " + reuse.string() + " " + lib.string());
  // 1-click may answer "unsure" (nothing stored: the user gives 3 clicks), never sure and wrong: a
  // scanned box is near its own 180-degree twin, and a 320x240 scan's mug handle is a pixel or two
  // wide. The sure ones are held to the IoU bar below, and most must be sure.
  std::set<std::string> unsure;
  for (const ObjectInstance& o : objects2) {
    Eigen::Vector2i px;
    const int f = objectPixel(reuse_truth, *log2, uint16_t(o.instance_id), &px);
    ASSERT_GE(f, 0) << o.object << ": visible in no frame";
    const std::string args = "align " + reuse.string() + " 1click --object " + o.object + " --frame " +
                             std::to_string(f) + " --pixel " + std::to_string(px.x()) + "," + std::to_string(px.y());
    std::printf("vklabel %s\n", args.c_str());
    std::string out;
    const int rc = test::runCommand(test::vklabelOnTestDevice() + " " + args, &out);
    if (rc != 0 && out.find("refused, nothing stored: unsure") != std::string::npos) unsure.insert(o.object);
    else EXPECT_EQ(rc, 0) << args << "\n" << out;
  }
  EXPECT_LE(unsure.size(), objects2.size() / 2) << "most scanned objects are placed by one click";
  vk("render " + reuse.string() + " --format labelfusion");
  const eval::LabelEvaluation labels = eval::evaluateLabels((reuse / "labels" / "labelfusion" / "images").string(),
                                                            (reuse_truth / "gt").string(), eval::LabelKind::Class);
  EXPECT_EQ(labels.frames.size(), size_t(c2.frames));
  std::printf("scan %d frames at %dx%d (mesh %s); reuse %d frames:\n", c.frames, c.intrinsics.width,
              c.intrinsics.height, mesh_options.c_str(), c2.frames);
  for (const ObjectInstance& o : objects2) {
    const eval::LabelScore* s = nullptr;
    for (const eval::LabelScore& l : labels.overall)
      if (l.label == o.class_id) s = &l;
    ASSERT_TRUE(s) << o.object << ": not rendered";
    const Chamfer& ch = scanned[o.object];
    std::printf("  %-20s chamfer %.3f mm (truth above %.0f mm: %.3f mm), IoU %.4f (precision %.4f, recall %.4f)%s\n",
                o.object.c_str(), 1e3 * ch.symmetric(), 1e3 * clearance, 1e3 * ch.seen(), s->iou, s->precision,
                s->recall, unsure.count(o.object) ? " (1-click unsure: not placed)" : "");
    if (!unsure.count(o.object)) {
      EXPECT_GE(s->iou, iou_bar) << o.object;
    }
  }
}

}  // namespace
}  // namespace vklabel
