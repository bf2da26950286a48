// vklabel align SCENE ...: the headless twin of every alignment action of the GUI (core/align,
// docs/alignment.md). Results go to the scene's objects file (atomic, earlier alignments kept);
// the table frame goes to scene.yaml.
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/align/cloud.h"
#include "core/align/color_refine.h"
#include "core/align/model.h"
#include "core/align/one_click.h"
#include "core/align/pick.h"
#include "core/align/refine.h"
#include "core/align/scene_objects.h"
#include "core/align/table.h"
#include "core/align/views.h"
#include "core/mesh/mesh_io.h"
#include "core/mesh/object_library.h"
#include "core/scene/scene.h"
#include "core/types/error.h"
#include "tools/vklabel/commands.h"

namespace vklabel::cli {

namespace {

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

// A scene point given as world coordinates or as a pixel of a log frame (`align SCENE pick`).
struct PointArgs {
  std::string world;   // "x,y,z"
  std::string pixels;  // "u,v" or "u,v;u,v;..."
  int frame = -1;
};

// `world_option` names the option of world points; `pixel_option` the one of pixels.
void addPointOptions(CLI::App* sub, PointArgs& a, const std::string& world_option, const std::string& world_help,
                     const std::string& pixel_option, const std::string& pixel_help) {
  sub->add_option(world_option, a.world, world_help);
  sub->add_option(pixel_option, a.pixels, pixel_help + " of log frame --frame (instead of " + world_option + ")");
  sub->add_option("--frame", a.frame, "Log frame the pixels are from (posed by the scene's trajectory)")
      ->check(CLI::NonNegativeNumber);
}

// The world points of `a`: parsed, or picked from the frame's depth (each printed, so a script's
// log shows what a pixel meant).
std::vector<Eigen::Vector3d> resolvePoints(const scene::Scene& s, const PointArgs& a, const std::string& world_option,
                                           const std::string& pixel_option) {
  VKL_CHECK(a.world.empty() != a.pixels.empty())
      << "give " << world_option << " (world x,y,z) or " << pixel_option << " with --frame N (image u,v)";
  VKL_CHECK(a.world.empty() || a.frame < 0)
      << "--frame N names the frame of " << pixel_option << "; with " << world_option
      << " give no --frame (one log frame as the cloud is --cloud-frame)";
  if (!a.world.empty()) return align::parsePoints(a.world, world_option);
  VKL_CHECK(a.frame >= 0) << pixel_option << " needs --frame N, the log frame the pixels are from";
  std::vector<Eigen::Vector3d> pts;
  for (const align::PixelPick& p : align::pickScenePixels(s, a.frame, align::parsePixels(a.pixels, pixel_option))) {
    std::fprintf(stderr, "vklabel align: frame %d pixel %g,%g -> %.4f,%.4f,%.4f (depth %.4f m)\n", a.frame,
                 p.pixel.x(), p.pixel.y(), p.p_world.x(), p.p_world.y(), p.p_world.z(), p.depth_m);
    pts.push_back(p.p_world);
  }
  return pts;
}

// One click: exactly one point.
Eigen::Vector3d resolveClick(const scene::Scene& s, const PointArgs& a) {
  const std::vector<Eigen::Vector3d> pts = resolvePoints(s, a, "--click", "--pixel");
  VKL_CHECK(pts.size() == 1) << (a.world.empty() ? "--pixel" : "--click") << ": one point expected, got "
                             << pts.size();
  return pts.front();
}

// The one policy for results that fail their checks: refused (exit status 1, nothing stored)
// unless --accept-failed, then stored with a warning.
void refuseUnlessAccepted(const std::string& what, const std::string& reason, bool accept_failed) {
  if (reason.empty()) return;
  VKL_CHECK(accept_failed) << what << ": refused, nothing stored: " << reason
                           << " (--accept-failed stores it anyway, marked as failed)";
  std::fprintf(stderr, "vklabel align: warning: %s failed its checks (%s); stored anyway (--accept-failed)\n",
               what.c_str(), reason.c_str());
}

void addCloudOptions(CLI::App* sub, CloudArgs& a) {
  sub->add_option("--cloud", a.options.cloud_path,
                  "Scene cloud PLY (points, or a mesh: sampled), or 'mesh' for scene.yaml's mesh (default: the "
                  "scene's map.ply, else its mesh, else log frames)");
  sub->add_option("--cloud-frame", a.frame, "Back-project this one log frame instead of the map");
  sub->add_option("--frames", a.options.frames, "Log frames merged when the scene has no map.ply")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  sub->add_option("--voxel", a.options.voxel_m, "Voxel size (m) of merged log frames; sample spacing of a mesh cloud")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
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

Mesh loadMesh(const ObjectClass& object) {
  std::vector<std::string> warnings;
  Mesh m = mesh::loadObjectMesh(object, &warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "vklabel align: warning: %s\n", w.c_str());
  return m;
}

// The colour fit's options (align::refineByColor) on a subcommand that places an object.
void addColorFitOptions(CLI::App* sub, align::ColorRefineOptions& o) {
  sub->add_flag("!--no-color-fit", o.enabled,
                "Keep the depth fit's pose: no polish against the log's colour images (on by default where the "
                "colour is registered to the depth)");
  sub->add_option("--color-fit-views", o.max_views, "Log frames the colour fit uses, evenly spread over those that "
                                                    "see the object")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
}

// Log frames that see the object, added to the cloud around it (align::addClickViews).
struct ViewArgs {
  align::ClickViewOptions options;
  std::string merge = "holes";
  std::string around;  // what the frames see, for messages
};

void addViewOptions(CLI::App* sub, ViewArgs& a, size_t default_frames, const std::string& around) {
  a.options.max_frames = default_frames;
  a.around = around;
  sub->add_option("--views", a.options.max_frames,
                  "Log frames that see " + around + " added to the cloud around it (depth through the trajectory; "
                  "0 = the cloud alone; none with --cloud-frame)")
      ->capture_default_str();
  sub->add_option("--views-merge", a.merge,
                  "How the views join the cloud there: holes (only where it has no surface), merge (beside it), "
                  "replace (the views alone)")
      ->capture_default_str();
}

// `cloud` with the views of ViewArgs around `centre_world` (within the reach of the model from a
// point on it), or as it is when none are asked for.
align::SceneCloud withViews(const scene::Scene& s, align::SceneCloud cloud, const CloudArgs& cloud_args,
                            ViewArgs views, const align::ModelCloud& model, const Eigen::Vector3d& centre_world) {
  if (views.options.max_frames == 0 || cloud_args.frame >= 0) return cloud;
  views.options.merge = align::parseViewMerge(views.merge, "--views-merge");
  size_t used = 0;
  cloud = align::addClickViews(s, cloud, centre_world, 2.0 * model.radius + 0.03, cloud_args.options.voxel_m,
                               views.options, &used);
  std::fprintf(stderr, "vklabel align: %zu log frame(s) that see %s added around it (%s)\n", used,
               views.around.c_str(), views.merge.c_str());
  return cloud;
}

void printFit(const char* what, const align::FitQuality& q) {
  std::printf("%s: RMSE %.2f mm, inliers %.1f %%, overlap %.1f %% -> %s\n", what, q.rmse_m * 1000,
              100 * q.inlier_fraction, 100 * q.overlap,
              q.passed ? "pass" : "FAIL");
}

void printAdded(const ObjectInstance& p) {
  const Eigen::Vector3d t = p.T_world_object.translation();
  std::printf("added instance %d: %s (class %d) at [%.4f %.4f %.4f]\n", p.instance_id,
              p.object.c_str(), p.class_id, t.x(), t.y(), t.z());
}

// `fit` polished by colour, with what the polish did on stderr.
align::PoseFit polishByColor(const scene::Scene& s, const mesh::ObjectLibrary& lib, const Mesh& mesh,
                             const align::AlignTarget& target, const align::ModelCloud& model, const align::PoseFit& fit,
                             const align::RefineOptions& refine, const align::ColorRefineOptions& options) {
  if (!options.enabled) return fit;
  const align::ColorRefinement r = align::refineByColor(s, lib, mesh, target, model, fit, refine, options);
  std::fprintf(stderr, "vklabel align: colour fit: %s\n", r.note.c_str());
  if (r.moved) printFit("colour fit", r.pose.quality);
  return r.pose;
}

// Each subcommand's options, and the scene folder they share.
struct AlignOptions {
  std::string folder;
  struct {
    int frame = -1;
    std::vector<std::string> pixels;
    bool json = false;
  } pick;
  struct {
    CloudArgs cloud;
    PointArgs click;
    align::TableOptions options;
    align::TableChecks checks;
    bool accept_failed = false;
  } table;
  struct {
    CloudArgs cloud;
    PointArgs scene_points;
    std::string object, model_points, points_file;
    ViewArgs views;
    align::RefineOptions refine;
    align::ColorRefineOptions color;
    bool accept_failed = false;
  } three_point;
  struct {
    CloudArgs cloud;
    PointArgs click;
    std::string object;
    ViewArgs views;
    align::OneClickOptions options;
    align::ColorRefineOptions color;
    bool accept_failed = false;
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

  // pick
  CLI::App* pick = align->add_subcommand("pick",
                                         "Map pixels of a log frame to world points (the frame's depth, median "
                                         "of a 5x5 window, and its trajectory pose); prints x,y,z lines");
  pick->add_option("--frame", o->pick.frame, "Log frame the pixels are from")->required()->check(CLI::NonNegativeNumber);
  pick->add_option("--pixel", o->pick.pixels, "Pixel u,v (column, row; pixel centres at integers); repeatable")
      ->required();
  pick->add_flag("--json", o->pick.json, "Print JSON: frame, and per pixel its depth and world point");
  pick->callback([o] {
    const scene::Scene s = scene::loadScene(o->folder);
    std::vector<Eigen::Vector2d> pixels;
    for (const std::string& text : o->pick.pixels)
      for (const Eigen::Vector2d& px : align::parsePixels(text, "--pixel")) pixels.push_back(px);
    const std::vector<align::PixelPick> picks = align::pickScenePixels(s, o->pick.frame, pixels);
    if (!o->pick.json) {
      for (const align::PixelPick& p : picks) std::printf("%.6f,%.6f,%.6f\n", p.p_world.x(), p.p_world.y(), p.p_world.z());
      return;
    }
    std::printf("{\"frame\": %d, \"points\": [", o->pick.frame);
    for (size_t i = 0; i < picks.size(); ++i) {
      const align::PixelPick& p = picks[i];
      std::printf("%s\n  {\"pixel\": [%.17g, %.17g], \"depth_m\": %.9g, \"valid_depths\": %d, "
                  "\"world\": [%.9f, %.9f, %.9f]}",
                  i ? "," : "", p.pixel.x(), p.pixel.y(), p.depth_m, p.valid_depths, p.p_world.x(), p.p_world.y(),
                  p.p_world.z());
    }
    std::printf("\n]}\n");
  });

  // table
  CLI::App* table = align->add_subcommand("table",
                                          "Fit the table plane around a clicked table point; store the table-up "
                                          "frame T_world_table in scene.yaml unless the fit fails its checks");
  addPointOptions(table, o->table.click, "--click", "A point on the table, x,y,z (world, metres)", "--pixel",
                  "A table pixel u,v");
  table->add_option("--radius", o->table.options.seed_radius_m, "RANSAC region around the click (m)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  table->add_option("--threshold", o->table.options.inlier_threshold_m, "RANSAC inlier distance (m)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  table->add_option("--min-inliers", o->table.checks.min_inlier_fraction,
                    "Least share of the region's points on the plane")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  table->add_option("--max-tilt", o->table.checks.max_tilt_deg,
                    "Largest angle (degrees) between the plane's normal and the cameras' up direction")
      ->capture_default_str()->check(CLI::Range(0.0, 180.0));
  table->add_flag("--accept-failed", o->table.accept_failed, "Store the plane even when it fails its checks");
  addCloudOptions(table, o->table.cloud);
  table->callback([o] {
    const scene::Scene s = scene::loadScene(o->folder);
    const Eigen::Vector3d click = resolveClick(s, o->table.click);
    const align::SceneCloud cloud = loadCloud(s, o->table.cloud);
    const align::TablePlane t = align::fitTablePlane(cloud, click, o->table.options);
    const align::TableVerdict v = align::checkTablePlane(t, align::sceneCameraPoses(s), o->table.checks);
    std::printf("table: normal [%.4f %.4f %.4f], offset %.4f m, %zu of %zu points (%.1f %%) within %.0f mm, "
                "RMS %.2f mm, %.1f degrees from the cameras' up -> %s\n",
                t.normal.x(), t.normal.y(), t.normal.z(), t.offset, t.inliers, t.region, 100 * v.inlier_fraction,
                o->table.options.inlier_threshold_m * 1000, t.rms_m * 1000, v.tilt_deg, v.passed ? "pass" : "FAIL");
    refuseUnlessAccepted("table", v.reason, o->table.accept_failed);
    align::saveTableFrame(s, t.T_world_table);
    std::printf("saved T_world_table to %s/scene.yaml\n", s.folder.c_str());
  });

  // 3point
  CLI::App* three = align->add_subcommand("3point",
                                          "Landmark fit from >= 3 scene points and the same points on the mesh, "
                                          "then crop + ICP; adds a new instance unless the fit fails its checks");
  three->add_option("--object", o->three_point.object, "Object name in the scene's library")->required();
  addPointOptions(three, o->three_point.scene_points, "--scene-points",
                  "Scene points \"x,y,z;x,y,z;x,y,z\" (world, metres)", "--pixels", "Scene pixels \"u,v;u,v;u,v\"");
  three->add_option("--model-points", o->three_point.model_points, "The same points on the mesh, in its frame, same order");
  three->add_option("--points-file", o->three_point.points_file, "File of pairs, one a line: sx sy sz mx my mz");
  three->add_option("--crop", o->three_point.refine.crop.distance_m, "Crop distance around the placed model (m)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  three->add_flag("--largest-cluster", o->three_point.refine.crop.largest_cluster,
                  "Keep only the largest connected part of the crop");
  three->add_option("--color-weight", o->three_point.refine.icp.color_weight_m,
                    "Coloured ICP: metres per unit of luminance difference on the finest level (0 = geometry only)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  three->add_option("--table-clearance", o->three_point.refine.quality.table_clearance_m,
                    "Scene points lower than this above the table (m) are not the object's")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  addViewOptions(three, o->three_point.views, 0, "the landmark nearest their centroid");
  addColorFitOptions(three, o->three_point.color);
  three->add_flag("--accept-failed", o->three_point.accept_failed, "Store the pose even when it fails the quality check");
  addCloudOptions(three, o->three_point.cloud);
  three->callback([o] {
    auto& a = o->three_point;
    const bool given = !a.scene_points.world.empty() || !a.scene_points.pixels.empty() || !a.model_points.empty();
    VKL_CHECK(a.points_file.empty() == given)
        << "3point: give --scene-points (or --frame N --pixels) with --model-points, or --points-file";
    const scene::Scene s = scene::loadScene(o->folder);
    std::vector<Eigen::Vector3d> scene_pts, model_pts;
    if (!a.points_file.empty()) {
      VKL_CHECK(a.scene_points.frame < 0) << "3point: --frame names the frame of --pixels, not of --points-file "
                                             "(one log frame as the cloud is --cloud-frame)";
      readPointsFile(a.points_file, scene_pts, model_pts);
    } else {
      scene_pts = resolvePoints(s, a.scene_points, "--scene-points", "--pixels");
      model_pts = align::parsePoints(a.model_points, "--model-points");
    }
    const mesh::ObjectLibrary lib = loadLibrary(s);
    const ObjectClass& object = lib.get(a.object);
    const Mesh mesh = loadMesh(object);
    const align::ModelCloud model = align::makeObjectModel(object, mesh);  // with the library's symmetries
    VKL_CHECK(!scene_pts.empty()) << "3point: no landmark pairs given";
    // A landmark is a surface point (their centroid need not be: it may lie inside the object,
    // hidden from every camera), so the views are of the one nearest the centroid.
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : scene_pts) centroid += p / double(scene_pts.size());
    const Eigen::Vector3d* centre = &scene_pts.front();
    for (const Eigen::Vector3d& p : scene_pts)
      if ((p - centroid).norm() < (*centre - centroid).norm()) centre = &p;
    const align::AlignTarget target =
        align::makeTarget(withViews(s, loadCloud(s, a.cloud), a.cloud, a.views, model, *centre), s.T_world_table,
                          a.refine.quality.table_clearance_m);
    double landmark_rms = 0.0;
    const align::PoseFit depth_fit =
        align::alignThreePoint(target, model, scene_pts, model_pts, a.refine, &landmark_rms);
    std::printf("landmarks: %zu pairs, residual %.1f mm after the rigid fit\n", scene_pts.size(), landmark_rms * 1000);
    printFit("ICP", depth_fit.quality);
    const align::PoseFit fit = polishByColor(s, lib, mesh, target, model, depth_fit, a.refine, a.color);
    refuseUnlessAccepted("3point", align::qualityProblems(fit.quality), a.accept_failed);
    printAdded(align::addAlignedObject(s, object, fit.T_world_object, fit.quality, "3-point"));
  });

  // 1click
  CLI::App* one = align->add_subcommand("1click",
                                        "Global pose search around one clicked object point, then ICP; adds a "
                                        "new instance unless unsure or failed");
  one->add_option("--object", o->one_click.object, "Object name in the scene's library")->required();
  addPointOptions(one, o->one_click.click, "--click", "A point on the object's surface, x,y,z (world, metres)",
                  "--pixel", "A pixel u,v on the object");
  one->add_flag("--accept-failed,--accept-unsure", o->one_click.accept_failed,
                "Store the best pose even when the search is unsure or it fails the quality check");
  one->add_option("--color-weight", o->one_click.options.refine.icp.color_weight_m,
                  "Coloured ICP in the refinement: metres per unit of luminance difference (0 = geometry only)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  addViewOptions(one, o->one_click.views, align::ClickViewOptions{}.max_frames, "the click");
  addColorFitOptions(one, o->one_click.color);
  addCloudOptions(one, o->one_click.cloud);
  one->callback([o] {
    const scene::Scene s = scene::loadScene(o->folder);
    const Eigen::Vector3d click = resolveClick(s, o->one_click.click);
    const mesh::ObjectLibrary lib = loadLibrary(s);
    const ObjectClass& object = lib.get(o->one_click.object);
    const Mesh mesh = loadMesh(object);
    const align::ModelCloud model = align::makeObjectModel(object, mesh);  // with the library's symmetries
    if (!s.T_world_table)
      std::fprintf(stderr,
                   "vklabel align: warning: no table frame yet (run 'align SCENE table'); the search "
                   "then cannot drop the table's points\n");
    const align::AlignTarget target = align::makeTarget(
        withViews(s, loadCloud(s, o->one_click.cloud), o->one_click.cloud, o->one_click.views, model, click),
        s.T_world_table);
    const align::OneClickResult r = align::alignOneClick(target, model, click, o->one_click.options);
    std::printf("1-click: %d hypotheses over %zu points; best score %.3f, runner-up %.3f\n", r.hypotheses,
                r.neighbourhood, r.best_score, r.runner_up_score);
    printFit("ICP", r.best.quality);
    std::string unsure = r.sure ? "" : "unsure, use 3 clicks: " + r.reason;
    std::optional<align::PoseFit> settled;
    if (!r.sure && !r.rivals.empty() && r.best.quality.passed && o->one_click.color.enabled) {
      // Answers the depth fit cannot tell apart: their outlines in the colour images may.
      const align::ColorSettlement c = align::settleByColor(s, lib, mesh, target, model, r.answers(),
                                                            o->one_click.options.refine, o->one_click.color);
      std::fprintf(stderr, "vklabel align: 1-click unsure (%s); %s\n", r.reason.c_str(), c.note.c_str());
      if (c.settled) {
        unsure.clear();
        std::fprintf(stderr, "vklabel align: colour fit: %s\n", c.answer.note.c_str());
        if (c.answer.moved) printFit("colour fit", c.answer.pose.quality);
        settled = c.answer.pose;
      }
    }
    refuseUnlessAccepted("1click", unsure, o->one_click.accept_failed);
    const align::PoseFit fit = settled ? *settled
                                       : polishByColor(s, lib, mesh, target, model, r.best,
                                                       o->one_click.options.refine, o->one_click.color);
    printAdded(align::addAlignedObject(s, object, fit.T_world_object, fit.quality, "1-click"));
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
