#include "core/tsdf/mesh_job.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>

#include "core/io/files.h"
#include "core/io/frame_prefetcher.h"
#include "core/io/generation.h"
#include "core/mesh/mesh_io.h"
#include "core/io/trajectory_io.h"
#include "core/scene/scene.h"
#include "core/tsdf/tsdf_engine.h"
#include "core/types/error.h"

namespace vklabel::tsdf {

namespace fs = std::filesystem;

namespace {

std::string extensionOf(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

}  // namespace

MeshResult meshScene(const gpu::Context& ctx, const MeshJobOptions& o, MeshObserver* observer) {
  validate(o.config);
  const std::string out = o.out.empty() ? (fs::path(o.scene) / "mesh.ply").string() : o.out;
  if (o.write) {
    const std::string ext = extensionOf(out);
    VKL_CHECK(ext == ".ply" || ext == ".obj") << out << ": unknown mesh format '" << ext << "' (write .ply or .obj)";
  }
  scene::Scene sc = scene::loadScene(o.scene);
  io::LogOptions log_options;
  if (!sc.files.camera.empty()) log_options.camera_file = sc.path(sc.files.camera);
  auto log = io::openLog(sc.path(sc.files.log), log_options);
  VKL_CHECK(log->size() > 0) << log->path() << ": the log has no frames";
  const std::string traj_path = sc.path(sc.files.trajectory);
  VKL_CHECK(fs::exists(traj_path)) << traj_path << ": no trajectory (run vklabel fuse first)";
  const Trajectory traj = io::readTrajectory(traj_path, log->camera().fps);
  const std::vector<int> pose = io::posesOfFrames(traj, *log, traj_path);
  const int n = int(log->size());
  int first_posed = 0, end_posed = n;
  while (first_posed < n && pose[size_t(first_posed)] < 0) ++first_posed;
  while (end_posed > first_posed && pose[size_t(end_posed - 1)] < 0) --end_posed;
  const int first = o.first_frame < 0 ? first_posed : o.first_frame;
  const int end = o.end_frame < 0 ? end_posed : o.end_frame;
  VKL_CHECK(first < end && end <= n) << "--frames " << first << ":" << end << ": outside the log " << log->path()
                                     << " (" << n << " frames; its trajectory covers " << first_posed << ":"
                                     << end_posed << ")";

  // The mesh in the scene folder and scene.yaml naming it are one generation of the folder
  // (io/generation.h), locked and known writable before integrating; a mesh written elsewhere is
  // one atomic file, written before the scene.yaml that names it.
  const bool in_scene = fs::weakly_canonical(fs::absolute(out).parent_path()) == fs::weakly_canonical(o.scene);
  std::optional<io::Generation> generation;
  if (o.write && (in_scene || o.record)) generation.emplace(o.scene);

  MeshResult r;
  r.K = log->camera().intrinsics;
  if (observer) observer->started(*log, first, end);
  TsdfEngine engine(ctx, r.K, o.config);
  r.capacity = engine.volume().capacity();
  r.device_bytes = engine.volume().deviceBytes();
  int posed = 0;
  for (int i = first; i < end; ++i) posed += pose[size_t(i)] >= 0;
  VKL_CHECK(posed > 0) << "--frames " << first << ":" << end << ": no frame there has a pose in " << traj_path
                       << " (it covers frames " << first_posed << ":" << end_posed << ")";
  r.unposed = (end - first) - posed;
  {
    io::FramePrefetcher frames(*log, size_t(first), size_t(end), 4);
    for (int i = first; i < end && !r.stopped; ++i) {
      const Frame f = frames.next();
      const int k = pose[size_t(i)];
      if (k < 0) continue;
      engine.integrate(f, traj.poses[size_t(k)].T_world_camera);
      ++r.frames;
      r.stopped = observer && !observer->frameDone(r.frames, posed);
    }
  }
  r.counts = engine.volume().counts();
  VKL_CHECK(r.counts.hash_full == 0) << "tsdf: the hash table overflowed (" << r.counts.hash_full
                                     << " insertions found no slot): raise --max-blocks";
  if (observer) observer->extracting();
  r.mesh = engine.extractMesh();
  r.mesh.name = fs::path(out).stem().string();
  if (!o.write) return r;
  VKL_CHECK(!r.mesh.empty()) << o.scene << ": the volume holds no surface (" << r.frames
                             << " frames integrated): check --bounds, --max-depth and the trajectory";
  mesh::saveMesh(in_scene ? generation->path(fs::path(out).filename().string()) : out, r.mesh);
  r.out = fs::absolute(out).lexically_normal().string();
  if (o.record) {
    sc.files.mesh = r.out;  // saveScene writes it relative to the folder
    scene::saveScene(sc, *generation);
  }
  if (generation) generation->commit();
  return r;
}

}  // namespace vklabel::tsdf
