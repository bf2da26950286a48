#include "core/eval/scene_poses.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include "core/eval/association.h"
#include "core/io/frame_source.h"
#include "core/io/trajectory_io.h"
#include "core/mesh/geometry.h"
#include "core/mesh/object_library.h"
#include "core/render/label_renderer.h"
#include "core/scene/scene.h"
#include "core/types/error.h"

namespace vklabel::eval {

namespace {

namespace fs = std::filesystem;

constexpr double kMaxPoseTimeOffsetS = 0.02;  // a pose belongs to a frame within this time (as `render`)
constexpr int kFramesPerRender = 16;          // bounds the rendered and sensor depth held at once

// T_world_camera of log frames [first, end) from a scene's trajectory, matched by timestamp.
std::vector<Eigen::Isometry3d> framePoses(const scene::Scene& sc, const io::FrameSource& log, int first, int end) {
  const std::string path = sc.path(sc.files.trajectory);
  VKL_CHECK(fs::exists(path)) << path << ": no trajectory (a scene needs trajectory.txt: run vklabel fuse or synth)";
  const Trajectory traj = io::readTrajectory(path, log.camera().fps);
  std::vector<double> frame_t, pose_t;
  for (int i = first; i < end; ++i) frame_t.push_back(log.timestamp(size_t(i)));
  for (const auto& p : traj.poses) pose_t.push_back(p.timestamp);
  std::vector<std::optional<Eigen::Isometry3d>> found(frame_t.size());
  for (const PosePair& p : associate(frame_t, pose_t, kMaxPoseTimeOffsetS))
    found[p.gt] = traj.poses[p.est].T_world_camera;
  std::vector<Eigen::Isometry3d> poses;
  for (size_t k = 0; k < found.size(); ++k) {
    VKL_CHECK(found[k]) << path << ": no pose within " << kMaxPoseTimeOffsetS << " s of log frame " << first + int(k)
                        << " (t = " << frame_t[k] << " s of " << log.path()
                        << "); limit --frames to the frames it covers";
    poses.push_back(*found[k]);
  }
  return poses;
}

void summarise(ErrorSummary& s, double v) {
  s.mean += v;  // the sum until finish()
  s.max = s.count ? std::max(s.max, v) : v;
  ++s.count;
}

void finish(ErrorSummary& s) {
  if (s.count) s.mean /= double(s.count);
}

struct Matched {
  const ObjectInstance* gt;
  const ObjectInstance* est;
  std::vector<Eigen::Vector3d> points;  // model vertices, object frame
  std::vector<Eigen::Isometry3d> symmetries;
  uint32_t mesh = 0;  // renderer's id
};

std::string describe(const ObjectInstance& o) { return o.object + " (instance " + std::to_string(o.instance_id) + ")"; }

}  // namespace

ScenePoseEvaluation evaluateScenePoses(const gpu::Context& ctx, const ScenePoseOptions& o) {
  const scene::Scene gt_scene = scene::loadScene(o.gt_scene), est_scene = scene::loadScene(o.est_scene);
  io::LogOptions log_options;
  if (!gt_scene.files.camera.empty()) log_options.camera_file = gt_scene.path(gt_scene.files.camera);
  const auto log = io::openLog(gt_scene.path(gt_scene.files.log), log_options);
  const int nframes = int(log->size());
  const int first = o.first_frame, end = o.end_frame < 0 ? nframes : o.end_frame;
  VKL_CHECK(first >= 0 && first < end && end <= nframes)
      << "--frames " << first << ":" << end << " is outside the " << nframes << " frames of " << log->path();
  const Intrinsics K = log->camera().intrinsics;
  const std::vector<Eigen::Isometry3d> gt_cameras = framePoses(gt_scene, *log, first, end);
  const std::vector<Eigen::Isometry3d> est_cameras = framePoses(est_scene, *log, first, end);

  const std::vector<ObjectInstance> gt_objects = scene::loadObjects(gt_scene.path(gt_scene.files.objects));
  const std::vector<ObjectInstance> est_objects = scene::loadObjects(est_scene.path(est_scene.files.objects));
  ScenePoseEvaluation result;
  result.first_frame = first;
  result.end_frame = end;
  result.taus = o.vsd.taus;

  // Symmetries from the ground truth's library, else the estimate's.
  std::optional<mesh::ObjectLibrary> library;
  for (const scene::Scene* sc : {&gt_scene, &est_scene})
    if (!library && !sc->files.library.empty()) library = mesh::ObjectLibrary::load(sc->path(sc->files.library));
  if (!library)
    result.warnings.push_back("neither scene has an object library: every object is scored as not symmetric");

  render::LabelRendererConfig config;
  config.intrinsics = K;
  config.mode = render::LabelMode::LabelsDepth;
  config.batch = kFramesPerRender;
  render::LabelRenderer renderer(ctx, config);
  mesh::MeshCache meshes;
  std::vector<Matched> matched;
  for (const ObjectInstance& g : gt_objects) {
    const auto e = std::find_if(est_objects.begin(), est_objects.end(),
                                [&](const ObjectInstance& x) { return x.instance_id == g.instance_id; });
    if (e == est_objects.end()) {
      result.missing.push_back(describe(g));
      continue;
    }
    VKL_CHECK(e->object == g.object) << est_scene.path(est_scene.files.objects) << ": instance " << g.instance_id
                                     << " is '" << e->object << "', but '" << g.object << "' in "
                                     << gt_scene.path(gt_scene.files.objects)
                                     << " (objects are matched by instance id: give the estimate the same ids)";
    const auto model = meshes.get(g.mesh_path, &result.warnings);
    VKL_CHECK(!model->positions.empty()) << g.mesh_path << ": the mesh of " << describe(g) << " has no vertices";
    Matched m{&g, &*e, {}, {}, renderer.addMesh(*model)};
    for (const Eigen::Vector3f& p : model->positions) m.points.push_back(p.cast<double>());
    ObjectSymmetries symmetries;
    if (library) {
      if (const ObjectClass* c = library->find(g.object)) {
        symmetries = mesh::objectSymmetries(*c, *model);
        if (c->symmetry == Symmetry::Discrete && symmetries.empty())
          result.warnings.push_back(library->source() + ": '" + g.object +
                                    "' is declared discrete but lists no symmetry_transforms: scored as not symmetric");
      } else {
        result.warnings.push_back(library->source() + ": no entry for '" + g.object + "': scored as not symmetric");
      }
    }
    m.symmetries = symmetryTransforms(symmetries, o.max_sym_disc_step);
    ObjectPoseErrors errors;
    errors.instance_id = g.instance_id;
    errors.object = g.object;
    errors.diameter = mesh::diameter(*model);
    errors.symmetry_transforms = m.symmetries.size();
    result.objects.push_back(std::move(errors));
    matched.push_back(std::move(m));
  }
  for (const ObjectInstance& e : est_objects)
    if (std::none_of(gt_objects.begin(), gt_objects.end(),
                     [&](const ObjectInstance& g) { return g.instance_id == e.instance_id; }))
      result.extra.push_back(describe(e));
  VKL_CHECK(!matched.empty()) << "no object of " << est_scene.path(est_scene.files.objects) << " is in "
                              << gt_scene.path(gt_scene.files.objects)
                              << " (objects are matched by instance id: give the estimate the ground truth's ids)";

  for (int chunk = first; chunk < end; chunk += kFramesPerRender) {
    const int chunk_end = std::min(end, chunk + kFramesPerRender);
    std::vector<ImageF32> sensor;
    for (int i = chunk; i < chunk_end; ++i) sensor.push_back(log->read(size_t(i)).depth);
    const std::vector<Eigen::Isometry3d> gt_chunk(gt_cameras.begin() + (chunk - first),
                                                  gt_cameras.begin() + (chunk_end - first));
    const std::vector<Eigen::Isometry3d> est_chunk(est_cameras.begin() + (chunk - first),
                                                   est_cameras.begin() + (chunk_end - first));
    for (size_t k = 0; k < matched.size(); ++k) {
      const Matched& m = matched[k];
      ObjectPoseErrors& errors = result.objects[k];
      // The model alone in each pose, as BOP renders it for VSD.
      const auto draw = [&](const std::vector<Eigen::Isometry3d>& cameras, const ObjectInstance& object) {
        return renderer.render(cameras, {{m.mesh, object.T_world_object, 1, 1}}, {}, false);
      };
      const std::vector<LabelFrame> gt_render = draw(gt_chunk, *m.gt), est_render = draw(est_chunk, *m.est);
      VsdOptions vsd = o.vsd;
      vsd.diameter = errors.diameter;
      for (int i = chunk; i < chunk_end; ++i) {
        const size_t f = size_t(i - chunk);
        const Eigen::Isometry3d T_est = est_chunk[f].inverse() * m.est->T_world_object;
        const Eigen::Isometry3d T_gt = gt_chunk[f].inverse() * m.gt->T_world_object;
        FramePoseErrors e;
        e.frame = i;
        e.add = add(T_est, T_gt, m.points);
        e.add_s = addS(T_est, T_gt, m.points);
        e.mssd = mssd(T_est, T_gt, m.points, m.symmetries);
        e.re_deg = rotationErrorDeg(T_est, T_gt);
        e.te = translationError(T_est, T_gt);
        const auto& depth = gt_render[f].depth.data;
        e.in_view = std::any_of(depth.begin(), depth.end(), [](float d) { return d > 0; });
        if (e.in_view) {
          e.mspd = mspd(T_est, T_gt, K, m.points, m.symmetries);
          e.vsd = eval::vsd(est_render[f].depth, gt_render[f].depth, sensor[f], K, vsd);
        }
        errors.frames.push_back(std::move(e));
      }
    }
  }
  for (ObjectPoseErrors& errors : result.objects) {
    for (const FramePoseErrors& e : errors.frames) {
      summarise(errors.add, e.add);
      summarise(errors.add_s, e.add_s);
      summarise(errors.mssd, e.mssd);
      summarise(errors.re_deg, e.re_deg);
      summarise(errors.te, e.te);
      if (e.mspd) summarise(errors.mspd, *e.mspd);
      for (double v : e.vsd) summarise(errors.vsd, v);
    }
    for (ErrorSummary* s :
         {&errors.add, &errors.add_s, &errors.mssd, &errors.mspd, &errors.re_deg, &errors.te, &errors.vsd})
      finish(*s);
  }
  return result;
}

}  // namespace vklabel::eval
