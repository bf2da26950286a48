#include "core/align/color_refine.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>

#include "core/align/cloud.h"
#include "core/io/frame_source.h"
#include "core/io/trajectory_io.h"
#include "core/types/error.h"

namespace vklabel::align {

namespace {

struct Placed {
  const SilhouetteMesh* mesh;
  Eigen::Isometry3d T_world_object;
};

std::string describeMove(const Eigen::Isometry3d& from, const Eigen::Isometry3d& to, double add_m) {
  const Eigen::Isometry3d d = from.inverse() * to;
  char text[96];
  std::snprintf(text, sizeof(text), "%.2f degrees and %.2f mm (the surface %.2f mm on average)",
                Eigen::AngleAxisd(d.linear()).angle() * 180.0 / M_PI, 1000.0 * d.translation().norm(), 1000.0 * add_m);
  return text;
}

// What the colour fit reads from the scene whatever pose it starts from: the log and its
// trajectory, the outlines of the object and of those placed before, and the colour images as
// they are read (a settlement fits two poses that see the same frames).
struct ColorScene {
  std::string traj_path;
  std::unique_ptr<io::FrameSource> log;
  Trajectory traj;
  Intrinsics K;
  SilhouetteMesh silhouette;
  std::map<std::string, SilhouetteMesh> meshes;  // of the objects placed before, once per class
  std::vector<Placed> placed;
  std::map<size_t, ImageRgb8> colors;  // by log frame

  const ImageRgb8& color(size_t i) {
    auto it = colors.find(i);
    if (it == colors.end()) it = colors.emplace(i, log->read(i).color).first;
    return it->second;
  }
};

// Fills `cs`; returns why the fit cannot run on this scene (empty when it can).
std::string loadColorScene(ColorScene& cs, const scene::Scene& scene, const mesh::ObjectLibrary& library,
                           const Mesh& object_mesh, const ColorRefineOptions& o) {
  cs.traj_path = scene.path(scene.files.trajectory);
  if (cs.traj_path.empty() || !std::filesystem::exists(cs.traj_path))
    return "not run: the scene has no trajectory to see the log frames through";
  io::LogOptions log_options;
  log_options.camera_file = scene.path(scene.files.camera);
  cs.log = io::openLog(scene.path(scene.files.log), log_options);
  if (!cs.log->camera().color_registered)
    return "not run: the log's colour is not registered to its depth (" + std::string(io::formatName(cs.log->format())) +
           "; a camera file with color_registered: true says otherwise)";
  cs.traj = io::readTrajectory(cs.traj_path);
  cs.K = cs.log->camera().intrinsics;
  cs.silhouette = makeSilhouetteMesh(object_mesh, o.max_triangles);
  const std::string objects_path = scene.path(scene.files.objects);
  if (!objects_path.empty() && std::filesystem::exists(objects_path))
    for (const ObjectInstance& other : scene::loadObjects(objects_path)) {
      auto it = cs.meshes.find(other.object);
      if (it == cs.meshes.end())
        it = cs.meshes.emplace(other.object, makeSilhouetteMesh(mesh::loadObjectMesh(library.get(other.object)),
                                                                o.max_triangles)).first;
      cs.placed.push_back({&it->second, other.T_world_object});
    }
  return "";
}

// The views of the object at the given poses: log frames where the first one's projection is
// inside the image enough, evenly spread, each a window round every pose's projection. Empty, with
// the reason in `why`, when the log has no colour.
std::vector<ColorView> viewsOf(ColorScene& cs, const std::vector<Eigen::Isometry3d>& poses, const ColorRefineOptions& o,
                               std::string& why) {
  const Intrinsics& K = cs.K;
  std::vector<std::pair<size_t, Eigen::Isometry3d>> seeing;
  const size_t candidates = std::max<size_t>(1, std::min(o.candidates, cs.log->size()));
  for (size_t c = 0; c < candidates; ++c) {
    const size_t i = candidates == 1 ? 0 : c * (cs.log->size() - 1) / (candidates - 1);
    Eigen::Isometry3d T_world_camera;
    try {
      T_world_camera = poseOfFrame(cs.traj, *cs.log, i, cs.traj_path);
    } catch (const Error&) {
      continue;  // a trajectory of part of the log
    }
    const std::optional<ProjectedBounds> bounds =
        projectedBounds(cs.silhouette, T_world_camera.inverse() * poses.front(), K);
    if (bounds && bounds->shareInImage(K) >= o.min_in_image) seeing.emplace_back(i, T_world_camera);
  }
  const size_t count = std::min(o.max_views, seeing.size());
  std::vector<ColorView> views;
  for (size_t k = 0; k < count; ++k) {
    const auto& [i, T_world_camera] = seeing[count == 1 ? 0 : k * (seeing.size() - 1) / (count - 1)];
    PixelBox box;
    for (const Eigen::Isometry3d& T_world_object : poses) {
      const PixelBox b = projectedBox(cs.silhouette, T_world_camera.inverse() * T_world_object, K, o.margin_px);
      if (b.pixels() == 0) continue;
      if (box.pixels() == 0) {
        box = b;
        continue;
      }
      const int u1 = std::max(box.u0 + box.width, b.u0 + b.width), v1 = std::max(box.v0 + box.height, b.v0 + b.height);
      box.u0 = std::min(box.u0, b.u0), box.v0 = std::min(box.v0, b.v0);
      box.width = u1 - box.u0, box.height = v1 - box.v0;
    }
    if (box.pixels() == 0) continue;
    const ImageRgb8& color = cs.color(i);
    if (color.empty()) {
      why = "not run: the log has no colour images";
      return {};
    }
    ColorView v{.frame = int(i), .T_world_camera = T_world_camera, .intrinsics = K, .box = box};
    v.bins = colorBins(color, box, o.fit.bins_per_channel);
    v.excluded.assign(box.pixels(), 0);
    SilhouetteBuffers buffers;
    for (const Placed& p : cs.placed)
      for (uint32_t c : rasterSilhouette(*p.mesh, (T_world_camera.inverse() * p.T_world_object).cast<float>(), K, box,
                                         buffers))
        v.excluded[c] = 1;
    views.push_back(std::move(v));
  }
  if (views.size() < o.min_views)
    why = "not run: " + std::to_string(views.size()) + " log frame(s) see the object whole enough, fewer than " +
          std::to_string(o.min_views);
  return views;
}

// refineByColor on a loaded scene.
ColorRefinement refineIn(ColorScene& cs, const AlignTarget& target, const ModelCloud& model, const PoseFit& depth_fit,
                         const RefineOptions& refine, const ColorRefineOptions& o) {
  ColorRefinement r;
  r.pose = depth_fit;
  const std::vector<ColorView> views = viewsOf(cs, {depth_fit.T_world_object}, o, r.note);
  r.views = views.size();
  if (!r.note.empty()) return r;

  r.color = fitColor(cs.silhouette, views, depth_fit.T_world_object, o.fit);
  const double add_m = symmetricAdd(model, depth_fit.T_world_object, r.color->T_world_object);
  const std::string move = describeMove(depth_fit.T_world_object, r.color->T_world_object, add_m);
  char cost[160];
  std::snprintf(cost, sizeof(cost), "%zu views, %d evaluations, cost %.4f -> %.4f per pixel", views.size(),
                r.color->evaluations, r.color->start_cost, r.color->end_cost);
  if (add_m > o.max_move_m) {
    char limit[64];
    std::snprintf(limit, sizeof(limit), " (more than %.1f mm)", o.max_move_m * 1000);
    r.note = "not kept: it moved the pose by " + move + limit + "; the depth fit's pose stays (" + cost + ")";
    return r;
  }
  const PoseFit judged = evaluatePose(target, model, r.color->T_world_object, refine);
  const std::string problems = qualityProblems(judged.quality, refine.quality);
  if (!problems.empty() && qualityProblems(depth_fit.quality, refine.quality).empty()) {
    r.note = "not kept: at its pose the depth fit's checks fail (" + problems + "); the depth fit's pose stays";
    return r;
  }
  r.pose = judged;
  r.pose.rounds = depth_fit.rounds;
  r.pose.icp_iterations = depth_fit.icp_iterations;
  r.moved = true;
  r.note = "moved the pose by " + move + " (" + cost + ")";
  return r;
}

}  // namespace

ColorRefinement refineByColor(const scene::Scene& scene, const mesh::ObjectLibrary& library, const Mesh& object_mesh,
                              const AlignTarget& target, const ModelCloud& model, const PoseFit& depth_fit,
                              const RefineOptions& refine, const ColorRefineOptions& o) {
  ColorRefinement r;
  r.pose = depth_fit;
  if (!o.enabled) {
    r.note = "off";
    return r;
  }
  ColorScene cs;
  r.note = loadColorScene(cs, scene, library, object_mesh, o);
  if (!r.note.empty()) return r;
  return refineIn(cs, target, model, depth_fit, refine, o);
}

ColorSettlement settleByColor(const scene::Scene& scene, const mesh::ObjectLibrary& library, const Mesh& object_mesh,
                              const AlignTarget& target, const ModelCloud& model, const std::vector<PoseFit>& answers,
                              const RefineOptions& refine, const ColorRefineOptions& options, const OutlineGate& gate) {
  ColorSettlement s;
  VKL_CHECK(answers.size() >= 2) << "settleByColor: needs two answers or more, got " << answers.size();
  if (!options.enabled) {
    s.note = "colour cannot tell: off";
    return s;
  }
  ColorScene cs;  // read once for every pose
  if (const std::string why = loadColorScene(cs, scene, library, object_mesh, options); !why.empty()) {
    s.note = "colour cannot tell: " + why;
    return s;
  }
  std::vector<ColorRefinement> polished;
  std::vector<Eigen::Isometry3d> poses;
  for (const PoseFit& a : answers) {
    polished.push_back(refineIn(cs, target, model, a, refine, options));
    if (!polished.back().color) {
      s.note = "colour cannot tell: " + polished.back().note;
      return s;
    }
    poses.push_back(polished.back().pose.T_world_object);
  }
  std::string why;
  const std::vector<ColorView> views = viewsOf(cs, poses, options, why);
  if (!why.empty()) {
    s.note = "colour cannot tell: " + why;
    return s;
  }
  // The answer every contest it enters goes its way: each challenger that beats the holder takes
  // its place, then the holder must beat every other answer.
  const auto contest = [&](size_t a, size_t b) {
    return contestOutlines(cs.silhouette, views, poses[a], poses[b], options.fit);
  };
  size_t holder = 0;
  for (size_t k = 1; k < poses.size(); ++k)
    if (const OutlineContest c = contest(holder, k);
        c.disputed >= gate.min_disputed && c.evidence <= -gate.min_evidence)
      holder = k;
  OutlineContest weakest{.evidence = std::numeric_limits<double>::infinity()};
  for (size_t k = 0; k < poses.size(); ++k) {
    if (k == holder) continue;
    const OutlineContest c = contest(holder, k);
    if (c.disputed < gate.min_disputed || c.evidence < weakest.evidence) weakest = c;
    if (c.disputed < gate.min_disputed) break;
  }
  const std::string who = holder == 0 ? "the best pose" : "rival " + std::to_string(holder);
  char line[256];
  std::snprintf(line, sizeof(line),
                "outlines of %zu answers: %s's colours likelier by %.2f nats a pixel where it and the closest other "
                "differ (%zu pixels of %zu, %zu views)",
                poses.size(), who.c_str(), weakest.evidence, weakest.disputed, weakest.covered, views.size());
  const std::string verdict = line;
  if (weakest.disputed < gate.min_disputed || weakest.evidence < gate.min_evidence) {
    char m[96];
    std::snprintf(m, sizeof(m), ": too close to tell (the gate: %.2f nats over %zu pixels or more)", gate.min_evidence,
                  gate.min_disputed);
    s.note = verdict + m;
    return s;
  }
  const ColorRefinement& winner = polished[holder];
  if (!qualityProblems(winner.pose.quality, refine.quality).empty()) {
    s.note = verdict + ", but it fails the depth fit's checks";
    return s;
  }
  s.settled = true;
  s.winner = holder;
  s.answer = winner;
  s.note = verdict;
  return s;
}

}  // namespace vklabel::align
