// vklabel bench mesh SCENE: TSDF integration speed (frames/s) and marching cubes time from GPU
// timestamps, the mesh's accuracy against the true surface when the scene has one (vklabel synth's
// gt/ depth), and optionally Open3D's TSDF on the same frames, poses, voxel and truncation
// (tools/bench_open3d_tsdf.py) in the same run, scored alike.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <unistd.h>

#include "core/eval/mesh_metrics.h"
#include "core/gpu/timing.h"
#include "core/io/folder_writer.h"
#include "core/io/image_io.h"
#include "core/io/trajectory_io.h"
#include "core/mesh/mesh_io.h"
#include "core/render/label_job.h"
#include "core/scene/scene.h"
#include "core/tsdf/mesh_job.h"
#include "core/types/error.h"
#include "tools/vklabel/bench/bench.h"
#include "tools/vklabel/bench/peer.h"
#include "tools/vklabel/gpu_options.h"
#include "tools/vklabel/tsdf_options.h"

namespace vklabel::cli {

namespace fs = std::filesystem;

namespace {

struct BenchMeshOptions {
  tsdf::MeshJobOptions job;
  std::string frames;
  std::string depth_noise = tsdf::depthNoiseText(tsdf::TsdfConfig{});  // a,b,z0
  int truth_stride = 5;  // every n-th frame's exact depth makes the true surface
  std::string python;    // --open3d
  std::string script = "tools/bench_open3d_tsdf.py";
  std::string open3d_device = "CPU:0";
  std::string save;      // write vklabel's mesh here too
  bool kernels = false;
  int repeats = 1;
};

// The scene's log, trajectory and the poses of frames [first, end), as the job reads them.
struct SceneFrames {
  std::unique_ptr<io::FrameSource> log;
  Trajectory traj;
  std::vector<int> pose;
  SceneFrames(const std::string& folder) {
    const scene::Scene sc = scene::loadScene(folder);
    io::LogOptions lo;
    if (!sc.files.camera.empty()) lo.camera_file = sc.path(sc.files.camera);
    log = io::openLog(sc.path(sc.files.log), lo);
    traj = io::readTrajectory(sc.path(sc.files.trajectory), log->camera().fps);
    pose = io::posesOfFrames(traj, *log, sc.path(sc.files.trajectory));
  }
};

// The true surface from gt/NNNNNN-depth.png of every stride-th posed frame; empty without gt/.
Mesh trueSurface(const std::string& folder, const SceneFrames& s, int first, int end, int stride, double max_depth_m) {
  Mesh truth;
  const fs::path gt = fs::path(folder) / "gt";
  if (!fs::is_directory(gt)) return truth;
  const double units = s.log->camera().depth_units_per_metre;
  for (int i = first; i < end; i += stride) {
    if (s.pose[size_t(i)] < 0) continue;
    char name[32];
    std::snprintf(name, sizeof(name), "%06d-depth.png", i);
    const ImageU16 raw = io::readPngU16((gt / name).string());
    ImageF32 depth(raw.width, raw.height);
    for (size_t p = 0; p < raw.data.size(); ++p) depth.data[p] = float(raw.data[p] / units);
    eval::addDepthSurface(truth, depth, s.log->camera().intrinsics, s.traj.poses[size_t(s.pose[size_t(i)])].T_world_camera,
                          {.max_depth_m = max_depth_m});
  }
  return truth;
}

void printAccuracy(const char* who, const Mesh& mesh, const Mesh& truth) {
  const eval::MeshAccuracy a = eval::meshAccuracy(mesh, truth);
  std::printf("%s mesh vs true surface: mean %.2f mm, p95 %.2f mm; %.1f %% of the seen surface within %.0f mm "
              "(%zu mesh vertices, %zu true)\n",
              who, 1e3 * a.mean_m, 1e3 * a.p95_m, 100 * a.completeness, 1e3 * a.within_m, a.mesh_vertices,
              a.true_vertices);
}

// The integrated frames as a plain folder with their poses as groundtruth.txt, for the peer.
struct PeerFolder {
  fs::path dir = fs::temp_directory_path() / ("vklabel-bench-mesh-" + std::to_string(::getpid()));
  PeerFolder(const SceneFrames& s, int first, int end) {
    std::error_code ec;
    fs::remove_all(dir, ec);
    std::fprintf(stderr, "open3d peer: writing frames %d:%d to %s\n", first, end, dir.c_str());
    io::FolderWriter writer(dir.string(), s.log->camera());
    Trajectory used;
    for (int i = first; i < end; ++i) {
      if (s.pose[size_t(i)] < 0) continue;
      Frame f = s.log->read(size_t(i));
      used.poses.push_back({f.timestamp, s.traj.poses[size_t(s.pose[size_t(i)])].T_world_camera});
      writer.write(f);
    }
    writer.setGroundTruth(used);
    writer.close();
  }
  ~PeerFolder() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  PeerFolder(const PeerFolder&) = delete;
  PeerFolder& operator=(const PeerFolder&) = delete;
};

}  // namespace

void registerBenchMesh(CLI::App& bench, const GlobalOptions& global) {
  auto o = std::make_shared<BenchMeshOptions>();
  tsdf::TsdfConfig& c = o->job.config;
  c.voxel_m = 0.004;
  CLI::App* sub = bench.add_subcommand(
      "mesh", "TSDF meshing speed (integration frames/s, marching cubes ms, from GPU timestamps) and accuracy against "
              "the true surface (synthetic scenes), optionally beside Open3D on the same frames");
  sub->add_option("scene", o->job.scene, "Scene folder (e.g. from vklabel synth)")->required();
  addTsdfOptions(*sub, c, o->depth_noise);  // the peer takes --min-weight too
  sub->add_flag("--kernels", o->kernels, "Also GPU time per kernel (of the last run)");
  sub->add_option("--repeats", o->repeats,
                  "Runs of the job (each followed by the peer's with --open3d); medians reported")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  sub->add_option("--frames", o->frames, "Log frames A:B (default: every frame with a pose)");
  sub->add_option("--truth-stride", o->truth_stride, "Every n-th frame's exact depth makes the true surface")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--save", o->save, "Also write vklabel's mesh here (.ply/.obj)");
  sub->add_option("--open3d", o->python, "Python with open3d: run tools/bench_open3d_tsdf.py on the same frames");
  sub->add_option("--open3d-script", o->script, "The peer script")->capture_default_str();
  sub->add_option("--open3d-device", o->open3d_device, "Open3D device (CPU:0, CUDA:0)")->capture_default_str();
  sub->callback([&global, o] {
    tsdf::MeshJobOptions job = o->job;
    job.write = false;
    if (!o->frames.empty()) render::parseFrameRange(o->frames, &job.first_frame, &job.end_frame);
    tsdf::parseDepthNoise(o->depth_noise, &job.config);
    gpu::Context ctx(contextOptions(global));
    gpu::Profiler profiler(ctx);
    VKL_CHECK(profiler.supported()) << ctx.info().name << ": no GPU timestamps; bench mesh needs them";
    profiler.setKernelTiming(o->kernels);
    const SceneFrames frames(job.scene);
    int first = job.first_frame, end = job.end_frame;
    if (first < 0 || end < 0) {  // the job's defaults: the posed span
      int a = 0, b = int(frames.pose.size());
      while (a < b && frames.pose[size_t(a)] < 0) ++a;
      while (b > a && frames.pose[size_t(b - 1)] < 0) --b;
      if (first < 0) first = a;
      if (end < 0) end = b;
    }
    const std::unique_ptr<PeerFolder> folder = o->python.empty() ? nullptr : std::make_unique<PeerFolder>(frames, first, end);
    char args[256];
    std::snprintf(args, sizeof(args), " --voxel %.6g --truncation %.6g --depth-max %.6g --weight-threshold %.6g --device %s --out ",
                  job.config.voxel_m, job.config.truncation(), job.config.max_depth_m, double(job.config.min_weight),
                  o->open3d_device.c_str());
    // vklabel and the peer take turns, so that both see the machine's drift alike.
    tsdf::MeshResult r;
    double wall_s = 0;
    std::vector<double> ours_ms, ours_mc, peer_ms, peer_mc;
    for (int k = 0; k < o->repeats; ++k) {
      profiler.resetSubmissions();
      profiler.resetKernelTimes();
      const auto t0 = std::chrono::steady_clock::now();
      r = tsdf::meshScene(ctx, job);
      wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const auto ms = profiler.submissionMs();
      ours_ms.push_back((ms.count("tsdf integrate") ? ms.at("tsdf integrate") : 0.0) / r.frames);
      ours_mc.push_back(ms.count("marching cubes") ? ms.at("marching cubes") : 0.0);
      if (!folder) {
        if (o->repeats > 1)
          std::printf("run %d of %d: integration vklabel %.3f ms/frame, marching cubes %.2f ms\n", k + 1, o->repeats,
                      ours_ms.back(), ours_mc.back());
        continue;
      }
      PeerProcess peer("open3d", o->python + " " + o->script + " " + folder->dir.string() + args +
                                     (folder->dir / "open3d-mesh.ply").string(),
                       "open3d integration: %lf ms/frame");
      peer_ms.push_back(peer.finish());
      double mc = 0;
      for (const auto& line : peer.lines()) std::sscanf(line.c_str(), "open3d marching cubes: %lf ms", &mc);
      peer_mc.push_back(mc);
      if (o->repeats > 1)
        std::printf("run %d of %d: integration vklabel %.3f ms/frame, open3d %.3f ms/frame (%.2fx)\n", k + 1,
                    o->repeats, ours_ms.back(), peer_ms.back(), ours_ms.back() / peer_ms.back());
    }
    const char* of = o->repeats > 1 ? " (median of the runs)" : "";
    std::printf("vklabel mesh on %s (%s): %d frames %d:%d at %dx%d, voxel %.1f mm, truncation %.1f mm (%.1f mm at "
                "%.1f m), weight reference %.2f m; %d run(s); load %s\n",
                ctx.info().name.c_str(), ctx.info().driver.c_str(), r.frames, first, end, r.K.width, r.K.height,
                1e3 * job.config.voxel_m, 1e3 * job.config.truncation(), 1e3 * job.config.maxTruncation(),
                job.config.max_depth_m, job.config.weight_reference_m, o->repeats, loadAverage().c_str());
    std::printf("vklabel integration: %.3f ms/frame GPU time (%.0f frames/s); marching cubes %.2f ms GPU time%s; "
                "whole job %.2f s wall (reading the log included)\n",
                median(ours_ms), 1e3 / median(ours_ms), median(ours_mc), of, wall_s);
    std::printf("vklabel volume: %u blocks of %u (%.1f MiB of voxels), %zu vertices, %zu triangles\n", r.counts.blocks,
                r.capacity, double(tsdf::voxelBytes(r.counts.blocks)) / (1 << 20), r.mesh.positions.size(),
                r.mesh.triangles.size());
    for (const auto& [kernel, t] : profiler.kernelTimes())  // the last run's
      std::printf("  kernel %-28s %10.2f ms in %llu dispatches\n", kernel.c_str(), t.ms, (unsigned long long)t.dispatches);
    if (!o->save.empty()) mesh::saveMesh(o->save, r.mesh);
    const Mesh truth = trueSurface(job.scene, frames, first, end, o->truth_stride, job.config.max_depth_m);
    if (!truth.empty()) printAccuracy("vklabel", r.mesh, truth);
    if (!folder) return;
    std::printf("open3d integration: %.3f ms/frame (%.0f frames/s); marching cubes %.2f ms%s\n", median(peer_ms),
                1e3 / median(peer_ms), median(peer_mc), of);
    std::printf("vklabel / open3d: integration %.2fx, marching cubes %.2fx the time%s (below 1: vklabel is faster)\n",
                median(ours_ms) / median(peer_ms), median(peer_mc) > 0 ? median(ours_mc) / median(peer_mc) : 0.0, of);
    if (!truth.empty()) printAccuracy("open3d", mesh::loadMesh((folder->dir / "open3d-mesh.ply").string()), truth);
  });
}

}  // namespace vklabel::cli
