// vklabel align SCENE ...: the headless twin of every alignment action of the GUI (core/align,
// docs/alignment.md). Results go to the scene's objects file (atomic, earlier alignments kept);
// the table frame goes to scene.yaml.
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "core/align/cloud.h"
#include "core/align/model.h"
#include "core/align/one_click.h"
#include "core/align/refine.h"
#include "core/align/scene_objects.h"
#include "core/align/table.h"
#include "core/mesh/mesh_io.h"
#include "core/mesh/object_library.h"
#include "core/scene/scene.h"
#include "core/types/error.h"
#include "tools/vklabel/commands.h"

namespace vklabel::cli {

namespace {

// "x,y,z" (commas or spaces) as a point; `what` names the option in errors.
Eigen::Vector3d parsePoint(const std::string& text, const std::string& what) {
  std::string t = text;
  for (char& c : t)
    if (c == ',') c = ' ';
  std::istringstream in(t);
  Eigen::Vector3d p;
  std::string rest;
  VKL_CHECK((in >> p.x() >> p.y() >> p.z()) && !(in >> rest) && p.allFinite())
      << what << ": '" << text << "' is not a point x,y,z (metres)";
  return p;
}

// "x,y,z;x,y,z;..." as points.
std::vector<Eigen::Vector3d> parsePoints(const std::string& text, const std::string& what) {
  std::vector<Eigen::Vector3d> pts;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ';'))
    if (item.find_first_not_of(" \t") != std::string::npos) pts.push_back(parsePoint(item, what));
  return pts;
}

// Landmark pairs from a file: one pair a line, "sx sy sz mx my mz" (scene point, then the same
// point on the model; commas allowed), '#' starts a comment.
void readPointsFile(const std::string& path, std::vector<Eigen::Vector3d>& scene_pts,
                    std::vector<Eigen::Vector3d>& model_pts) {
  std::ifstream in(path);
  VKL_CHECK(in) << path << ": cannot open the points file";
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    line = line.substr(0, line.find('#'));
    for (char& c : line)
      if (c == ',') c = ' ';
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;  // blank or comment line
    std::istringstream ls(line);
    double v[6];
    std::string rest;
    VKL_CHECK((ls >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5]) && !(ls >> rest))
        << path << ":" << n << ": expected 6 numbers (scene x y z, then model x y z)";
    scene_pts.emplace_back(v[0], v[1], v[2]);
    model_pts.emplace_back(v[3], v[4], v[5]);
  }
}

struct CloudArgs {
  align::SceneCloudOptions options;
  int frame = -1;
  double min_confidence = -1.0;
};

void addCloudOptions(CLI::App* sub, CloudArgs& a) {
  sub->add_option("--cloud", a.options.cloud_path, "Scene cloud PLY (default: the scene's map.ply, else log frames)");
  sub->add_option("--frame", a.frame, "Back-project this one log frame instead of the map");
  sub->add_option("--frames", a.options.frames, "Log frames merged when the scene has no map.ply")
      ->check(CLI::Range(1, 100000));
  sub->add_option("--voxel", a.options.voxel_m, "Voxel size (m) of merged log frames")->check(CLI::PositiveNumber);
  sub->add_option("--min-confidence", a.min_confidence, "Drop map surfels below this confidence");
}

align::SceneCloud loadCloud(const scene::Scene& s, CloudArgs a) {
  if (a.frame >= 0) a.options.frame = a.frame;
  if (a.min_confidence >= 0) a.options.min_confidence = a.min_confidence;
  std::string source;
  align::SceneCloud cloud = align::loadSceneCloud(s, a.options, &source);
  std::fprintf(stderr, "vklabel align: scene cloud from %s\n", source.c_str());
  return cloud;
}

mesh::ObjectLibrary loadLibrary(const scene::Scene& s) {
  return mesh::ObjectLibrary::load(scene::libraryPath(s));
}

align::ModelCloud loadModel(const ObjectClass& object) {
  std::vector<std::string> warnings;
  const Mesh m = mesh::loadObjectMesh(object, &warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "vklabel align: warning: %s\n", w.c_str());
  return align::makeModelCloud(m);
}

void printFit(const char* what, const align::FitQuality& q) {
  std::printf("%s: RMSE %.2f mm, inliers %.1f %%, overlap %.1f %% -> %s\n", what, q.rmse_m * 1000,
              100 * q.inlier_fraction, 100 * q.overlap,
              q.passed ? "pass" : "FAIL (check it, or redo with other points)");
}

void printAdded(const ObjectInstance& p) {
  const Eigen::Vector3d t = p.T_world_object.translation();
  std::printf("added instance %d: %s (class %d) at [%.4f %.4f %.4f]\n", p.instance_id,
              p.object.c_str(), p.class_id, t.x(), t.y(), t.z());
}

// Each subcommand's options, and the scene folder they share.
struct AlignOptions {
  std::string folder;
  struct {
    CloudArgs cloud;
    std::string click;
    align::TableOptions options;
  } table;
  struct {
    CloudArgs cloud;
    std::string object, scene_points, model_points, points_file;
    align::RefineOptions refine;
  } three_point;
  struct {
    CloudArgs cloud;
    std::string object, click;
    bool accept_unsure = false;
  } one_click;
  int remove_instance = 0;
};

}  // namespace

void registerAlign(CLI::App& app, const GlobalOptions&) {
  auto o = std::make_shared<AlignOptions>();
  CLI::App* align = app.add_subcommand(
      "align",
      "Place object meshes in a scene (docs/alignment.md): table plane, 3-point landmark fit, 1-click search, "
      "each refined by ICP. Results go to the scene's objects file.");
  align->add_option("scene", o->folder, "Scene folder")->required();
  align->require_subcommand(1);

  // table
  CLI::App* table = align->add_subcommand("table",
                                          "Fit the table plane around a clicked table point; store the table-up "
                                          "frame T_world_table in scene.yaml");
  table->add_option("--click", o->table.click, "A point on the table, x,y,z (world, metres)")->required();
  table->add_option("--radius", o->table.options.seed_radius_m, "RANSAC region around the click (m)")
      ->check(CLI::PositiveNumber);
  table->add_option("--threshold", o->table.options.inlier_threshold_m, "RANSAC inlier distance (m)")
      ->check(CLI::PositiveNumber);
  addCloudOptions(table, o->table.cloud);
  table->callback([o] {
    const scene::Scene s = scene::loadScene(o->folder);
    const align::SceneCloud cloud = loadCloud(s, o->table.cloud);
    const align::TablePlane t = align::fitTablePlane(cloud, parsePoint(o->table.click, "--click"), o->table.options);
    align::saveTableFrame(s, t.T_world_table);
    std::printf("table: normal [%.4f %.4f %.4f], offset %.4f m, %zu of %zu points within %.0f mm, RMS %.2f mm\n",
                t.normal.x(), t.normal.y(), t.normal.z(), t.offset, t.inliers, t.region,
                o->table.options.inlier_threshold_m * 1000, t.rms_m * 1000);
    std::printf("saved T_world_table to %s/scene.yaml\n", s.folder.c_str());
  });

  // 3point
  CLI::App* three = align->add_subcommand("3point",
                                          "Landmark fit from >= 3 scene points and the same points on the mesh, "
                                          "then crop + ICP; adds a new instance");
  three->add_option("--object", o->three_point.object, "Object name in the scene's library")->required();
  three->add_option("--scene-points", o->three_point.scene_points, "Scene points \"x,y,z;x,y,z;x,y,z\" (world, metres)");
  three->add_option("--model-points", o->three_point.model_points, "The same points on the mesh, in its frame, same order");
  three->add_option("--points-file", o->three_point.points_file, "File of pairs, one a line: sx sy sz mx my mz");
  three->add_option("--crop", o->three_point.refine.crop.distance_m, "Crop distance around the placed model (m)")
      ->check(CLI::PositiveNumber);
  three->add_flag("--largest-cluster", o->three_point.refine.crop.largest_cluster,
                  "Keep only the largest connected part of the crop");
  addCloudOptions(three, o->three_point.cloud);
  three->callback([o] {
    std::vector<Eigen::Vector3d> scene_pts, model_pts;
    VKL_CHECK(o->three_point.points_file.empty() != (o->three_point.scene_points.empty() && o->three_point.model_points.empty()))
        << "3point: give --scene-points and --model-points, or --points-file";
    if (!o->three_point.points_file.empty()) {
      readPointsFile(o->three_point.points_file, scene_pts, model_pts);
    } else {
      scene_pts = parsePoints(o->three_point.scene_points, "--scene-points");
      model_pts = parsePoints(o->three_point.model_points, "--model-points");
    }
    const scene::Scene s = scene::loadScene(o->folder);
    const mesh::ObjectLibrary lib = loadLibrary(s);
    const ObjectClass& object = lib.get(o->three_point.object);
    const align::ModelCloud model = loadModel(object);
    const align::AlignTarget target = align::makeTarget(loadCloud(s, o->three_point.cloud), s.T_world_table);
    double landmark_rms = 0.0;
    const align::PoseFit fit = align::alignThreePoint(target, model, scene_pts, model_pts, o->three_point.refine, &landmark_rms);
    std::printf("landmarks: %zu pairs, residual %.1f mm after the rigid fit\n", scene_pts.size(), landmark_rms * 1000);
    printFit("ICP", fit.quality);
    printAdded(align::addAlignedObject(s, object, fit.T_world_object, fit.quality, "3-point"));
  });

  // 1click
  CLI::App* one = align->add_subcommand("1click",
                                        "Global pose search around one clicked object point, then ICP; adds a "
                                        "new instance unless unsure");
  one->add_option("--object", o->one_click.object, "Object name in the scene's library")->required();
  one->add_option("--click", o->one_click.click, "A point on the object's surface, x,y,z (world, metres)")->required();
  one->add_flag("--accept-unsure", o->one_click.accept_unsure, "Store the best pose even when the search is unsure");
  addCloudOptions(one, o->one_click.cloud);
  one->callback([o] {
    const scene::Scene s = scene::loadScene(o->folder);
    const mesh::ObjectLibrary lib = loadLibrary(s);
    const ObjectClass& object = lib.get(o->one_click.object);
    const align::ModelCloud model = loadModel(object);
    if (!s.T_world_table)
      std::fprintf(stderr,
                   "vklabel align: warning: no table frame yet (run 'align SCENE table'); the search "
                   "then cannot drop the table's points\n");
    const align::AlignTarget target = align::makeTarget(loadCloud(s, o->one_click.cloud), s.T_world_table);
    const align::OneClickResult r = align::alignOneClick(target, model, parsePoint(o->one_click.click, "--click"));
    std::printf("1-click: %d hypotheses over %zu points; best score %.3f, runner-up %.3f\n", r.hypotheses,
                r.neighbourhood, r.best_score, r.runner_up_score);
    printFit("ICP", r.best.quality);
    VKL_CHECK(r.sure || o->one_click.accept_unsure) << "1click: unsure: use 3 clicks (" << r.reason << ")";
    if (!r.sure) std::printf("unsure (%s); stored anyway (--accept-unsure)\n", r.reason.c_str());
    printAdded(align::addAlignedObject(s, object, r.best.T_world_object, r.best.quality, "1-click"));
  });

  // list
  CLI::App* list = align->add_subcommand("list", "List the placed objects with their fit statistics");
  list->callback([o] {
    const scene::Scene s = scene::loadScene(o->folder);
    const auto objects = scene::loadObjects(s.path(s.files.objects));
    std::printf("%-8s %-24s %5s  %-12s %8s %8s %8s %5s  %s\n", "instance", "object", "class", "method", "rmse_mm",
                "inliers", "overlap", "pass", "position");
    for (const auto& p : objects) {
      const Eigen::Vector3d t = p.T_world_object.translation();
      const FitStats f = p.fit.value_or(FitStats{});
      std::printf("%-8d %-24s %5d  %-12s %8.2f %7.1f%% %7.1f%% %5s  [%.4f %.4f %.4f]\n", p.instance_id,
                  p.object.c_str(), p.class_id, p.fit ? f.method.c_str() : "-", f.rmse_m * 1000,
                  100 * f.inlier_fraction, 100 * f.overlap, p.fit ? (f.passed ? "yes" : "no") : "-", t.x(), t.y(),
                  t.z());
    }
    if (objects.empty()) std::printf("(no objects placed)\n");
  });

  // remove
  CLI::App* remove = align->add_subcommand("remove", "Remove one placed instance");
  remove->add_option("--instance", o->remove_instance, "Instance id (see 'align SCENE list')")->required();
  remove->callback([o] {
    const scene::Scene s = scene::loadScene(o->folder);
    const ObjectInstance p = align::removeAlignedObject(s, o->remove_instance);
    std::printf("removed instance %d (%s)\n", p.instance_id, p.object.c_str());
  });
}

}  // namespace vklabel::cli
