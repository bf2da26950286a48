// End to end on a synthetic scene at 640x480, as a user labels a recording: `vklabel synth`, then
// `fuse` (the estimated trajectory and map, not the ground truth), `align table` from one pixel,
// `align 3point` from three pixels per object (the same points on the mesh, clicked up to 3 mm
// off), `render`; the rendered class labels against the generator's ground truth (gt/).
// Acceptance: IoU >= 0.97 per object, thin ones included (the banana here). CI runs a short
// recording; tools/e2e_synth.sh runs a longer one, with the scissors, through the same test
// ($VKLABEL_E2E_FRAMES, $VKLABEL_E2E_ORBIT_DEG, $VKLABEL_E2E_OBJECTS, $VKLABEL_E2E_SEED,
// $VKLABEL_E2E_FUSE_ARGS, $VKLABEL_E2E_ALIGN_ARGS);
// docs/alignment.md has the results of both (the scissors reach the bar through the colour fit
// that `align 3point` runs after ICP).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>

#include "core/align/pick.h"
#include "core/eval/label_images.h"
#include "core/eval/scene_poses.h"
#include "core/eval/trajectory_metrics.h"
#include "core/io/frame_source.h"
#include "core/io/trajectory_io.h"
#include "core/scene/scene.h"
#include "core/synth/synth.h"
#include "tests/support/align_test_util.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;

int envInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

std::string point(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%.6f,%.6f,%.6f", p.x(), p.y(), p.z());
  return buf;
}

class EndToEnd : public test::GpuTest {};

TEST_F(EndToEnd, ThreeClicksPerObjectGiveLabelsOfTheGroundTruth) {
  VKLABEL_REQUIRE_DATA(models, "ycb-models");
  const fs::path root = test::freshOutputDir("align-e2e");
  const fs::path truth = root / "synth", fused = root / "fused";

  synth::SynthConfig c;
  c.models_dir = models.string();
  // $VKLABEL_E2E_OBJECTS (comma-separated) replaces CI's choice. (Not the black marker: the sensor
  // model, as a Kinect, measures no depth on it.)
  c.objects = {"011_banana", "003_cracker_box", "025_mug", "005_tomato_soup_can", "006_mustard_bottle"};
  if (const char* list = std::getenv("VKLABEL_E2E_OBJECTS"); list && *list) {
    c.objects.clear();
    std::stringstream in(list);
    for (std::string name; std::getline(in, name, ',');) c.objects.push_back(name);
  }
  c.frames = envInt("VKLABEL_E2E_FRAMES", 8);
  c.orbit_degrees = envInt("VKLABEL_E2E_ORBIT_DEG", 30);
  c.intrinsics = test::centredCamera(640, 480, 525.0);
  c.seed = uint32_t(envInt("VKLABEL_E2E_SEED", 4));  // 4: every object in every view of the short orbit
  synth::generate(ctx(), c, truth.string());

  const auto vk = [&](const std::string& args) {
    std::string out;
    std::printf("vklabel %s\n", args.c_str());  // the recipe, to repeat by hand
    const int rc = test::runCommand(test::vklabelOnTestDevice() + " " + args, &out);
    EXPECT_EQ(rc, 0) << args << "\n" << out;
    return out;
  };
  // $VKLABEL_E2E_FUSE_ARGS: more `fuse` options (e.g. --refine-poses), to compare their labels.
  const char* fuse_args = std::getenv("VKLABEL_E2E_FUSE_ARGS");
  vk("fuse " + (truth / "log").string() + " -o " + fused.string() + " --library " +
     (truth / "object_data.yaml").string() + " --quiet" +
     (fuse_args && *fuse_args ? std::string(" ") + fuse_args : ""));

  const scene::Scene gt_scene = scene::loadScene(truth.string());
  const auto log = io::openLog(gt_scene.path(gt_scene.files.log));
  const Trajectory traj = io::readTrajectory(gt_scene.path(gt_scene.files.trajectory));
  const std::vector<ObjectInstance> objects = scene::loadObjects(gt_scene.path(gt_scene.files.objects));
  ASSERT_EQ(objects.size(), c.objects.size());
  const auto instances = [&](int f) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06d-instance.png", f);
    return eval::readLabelImage((truth / "gt" / name).string());
  };
  const Intrinsics& K = c.intrinsics;

  // The table: a background pixel of frame 0 on the table plane, 12 cm from every object.
  {
    const Frame f = log->read(0);
    const ImageU16 ids = instances(0);
    bool found = false;
    for (int v = K.height / 2; v < K.height - 8 && !found; v += 8)
      for (int u = 8; u < K.width - 8 && !found; u += 8) {
        const double d = f.depth.at(u, v);
        if (ids.at(u, v) != 0 || d <= 0) continue;
        const Eigen::Vector3d p =
            traj.poses[0].T_world_camera * Eigen::Vector3d((u - K.cx) / K.fx * d, (v - K.cy) / K.fy * d, d);
        bool clear = std::abs((gt_scene.T_world_table->inverse() * p).z()) < 0.003;
        for (const ObjectInstance& o : objects)
          clear = clear && (o.T_world_object.translation() - p).head<2>().norm() > 0.12;
        if (clear) {
          vk("align " + fused.string() + " table --frame 0 --pixel " + std::to_string(u) + "," + std::to_string(v));
          found = true;
        }
      }
    ASSERT_TRUE(found) << "a table pixel to click";
  }

  // Per object, in the ground truth's order (so that the instance ids agree), three pixels as a
  // user would click them: on the object away from its edges, where the sensor's 5x5 window is
  // smooth (a Kinect has no depth on near or dark parts), two far apart and the third in the middle
  // half between them farthest from their line; in the frame where they span the largest triangle.
  const auto spreadTriple = [](const std::vector<Eigen::Vector3d>& p, std::array<size_t, 3>& out) {
    size_t a = 0, b = 0, k = 0;
    for (size_t i = 0; i < p.size(); ++i)
      if ((p[i] - p[a]).norm() > (p[b] - p[a]).norm()) b = i;
    for (size_t i = 0; i < p.size(); ++i)
      if ((p[i] - p[b]).norm() > (p[a] - p[b]).norm()) a = i;
    const Eigen::Vector3d ab = p[b] - p[a];
    if (ab.squaredNorm() == 0) return 0.0;
    double best_off = 0;
    for (size_t i = 0; i < p.size(); ++i) {
      const double along = (p[i] - p[a]).dot(ab) / ab.squaredNorm(), off = (p[i] - p[a] - along * ab).norm();
      if (along > 0.25 && along < 0.75 && off > best_off) k = i, best_off = off;
    }
    out = {a, b, k};
    return best_off * ab.norm();
  };
  // $VKLABEL_E2E_ALIGN_ARGS: more `align 3point` options (e.g. --views 8), to compare their labels.
  const char* align_env = std::getenv("VKLABEL_E2E_ALIGN_ARGS");
  const std::string align_args = align_env && *align_env ? std::string(" ") + align_env : "";
  std::mt19937 rng(11);
  for (const ObjectInstance& o : objects) {
    int best = -1;
    double best_area = 0;
    std::vector<Eigen::Vector2d> picked;
    for (int f = 0; f < int(log->size()); ++f) {
      const ImageU16 ids = instances(f);
      const Frame frame = log->read(size_t(f));
      std::vector<Eigen::Vector2i> pixels;
      std::vector<Eigen::Vector3d> points;  // camera frame
      for (int v = 2; v < K.height - 2; ++v)
        for (int u = 2; u < K.width - 2; ++u) {
          const double d = frame.depth.at(u, v);
          bool in = d > 0;
          for (int dv = -2; dv <= 2 && in; ++dv)
            for (int du = -2; du <= 2; ++du)
              in = in && ids.at(u + du, v + dv) == o.instance_id && std::abs(frame.depth.at(u + du, v + dv) - d) < 0.005;
          if (!in) continue;
          pixels.emplace_back(u, v);
          points.emplace_back((u - K.cx) / K.fx * d, (v - K.cy) / K.fy * d, d);
        }
      std::array<size_t, 3> t{};
      const double area = pixels.size() >= 30 ? spreadTriple(points, t) : 0.0;
      if (area <= best_area) continue;
      best = f, best_area = area, picked.clear();
      for (size_t i : t) picked.push_back(pixels[i].cast<double>());
    }
    ASSERT_GE(best, 0) << o.object << ": visible in no frame";
    // The same points on the mesh: where the ground truth puts the picked scene points.
    std::string pixel_arg, model_arg;
    for (const align::PixelPick& p : align::pickScenePixels(gt_scene, best, picked)) {
      char px[32];
      std::snprintf(px, sizeof(px), "%s%d,%d", pixel_arg.empty() ? "" : ";", int(p.pixel.x()), int(p.pixel.y()));
      pixel_arg += px;
      if (!model_arg.empty()) model_arg += ';';
      model_arg += point(o.T_world_object.inverse() * p.p_world + test::ballNoise(rng, 0.003));
    }
    const std::string out = vk("align " + fused.string() + " 3point --object " + o.object + " --frame " +
                               std::to_string(best) + " --pixels \"" + pixel_arg + "\" --model-points \"" + model_arg +
                               "\"" + align_args);
    // The colour fit runs on this log (its colour is registered to its depth) unless switched off.
    if (align_args.find("--no-color-fit") == std::string::npos) {
      const size_t line = out.find("colour fit: ");
      ASSERT_NE(line, std::string::npos) << o.object << ":\n" << out;
      std::printf("  %s %s\n", o.object.c_str(), out.substr(line, out.find('\n', line) - line).c_str());
      EXPECT_EQ(out.find("colour fit: not run"), std::string::npos) << o.object << ":\n" << out;
    }
  }

  vk("render " + fused.string() + " --format labelfusion");
  const eval::LabelEvaluation labels = eval::evaluateLabels((fused / "labels" / "labelfusion" / "images").string(),
                                                            (truth / "gt").string(), eval::LabelKind::Class);
  EXPECT_EQ(labels.frames.size(), size_t(c.frames));
  const eval::ScenePoseEvaluation poses =
      eval::evaluateScenePoses(ctx(), {.gt_scene = truth.string(), .est_scene = fused.string()});
  std::printf("%d frames at 640x480, %d-degree orbit:\n", c.frames, int(c.orbit_degrees));
  {
    // The fused camera poses against the generator's, rigidly aligned (TUM's ATE alignment), per
    // frame in the camera: what the trajectory alone contributes to every object's ADD.
    const Trajectory est = io::readTrajectory((fused / "trajectory.txt").string());
    const eval::AteResult ate = eval::computeAte(traj, est);
    std::vector<double> t_mm, r_deg;
    for (const eval::PosePair& p : ate.pairs) {
      const Eigen::Isometry3d d =
          traj.poses[p.gt].T_world_camera.inverse() * ate.alignment.apply(est.poses[p.est].T_world_camera);
      t_mm.push_back(1e3 * d.translation().norm());
      r_deg.push_back(eval::rotationAngle(d.linear()) * 180.0 / 3.14159265358979);
    }
    const eval::ErrorStats t = eval::errorStats(t_mm), r = eval::errorStats(r_deg);
    std::printf("  camera poses vs ground truth (rigidly aligned, %zu frames): %.2f mm mean, %.2f max; %.3f deg mean, "
                "%.3f max (ATE RMSE %.2f mm)\n", t.count, t.mean, t.max, r.mean, r.max, 1e3 * ate.translation.rmse);
  }
  for (const ObjectInstance& o : objects) {
    const eval::LabelScore* s = nullptr;
    for (const eval::LabelScore& l : labels.overall)
      if (l.label == o.class_id) s = &l;
    const eval::ObjectPoseErrors* e = nullptr;
    for (const eval::ObjectPoseErrors& p : poses.objects)
      if (p.instance_id == o.instance_id) e = &p;
    ASSERT_TRUE(s && e) << o.object << ": not rendered or not aligned";
    // ADD per frame: a spread over the frames is the trajectory's, a floor the alignment's.
    double add_min = 1e9;
    for (const eval::FramePoseErrors& f : e->frames) add_min = std::min(add_min, f.add);
    std::printf("  %-20s IoU %.4f (precision %.4f, recall %.4f), ADD %.2f mm (frames %.2f-%.2f), ADD-S %.2f mm\n",
                o.object.c_str(), s->iou, s->precision, s->recall, e->add.mean * 1000, add_min * 1000,
                e->add.max * 1000, e->add_s.mean * 1000);
    EXPECT_GE(s->iou, 0.97) << o.object;
  }
}

}  // namespace
}  // namespace vklabel
