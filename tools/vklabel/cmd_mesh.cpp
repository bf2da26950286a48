// vklabel mesh SCENE: the scene's TSDF mesh (core/tsdf/mesh_job.h) with progress and memory on
// the terminal.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "core/mesh/mesh_io.h"
#include "core/render/label_job.h"
#include "core/scene/scene.h"
#include "core/tsdf/mesh_job.h"
#include "tools/vklabel/commands.h"
#include "tools/vklabel/gpu_options.h"
#include "tools/vklabel/mesh_object.h"
#include "tools/vklabel/tsdf_options.h"

namespace vklabel::cli {

namespace {

struct MeshOptions {
  tsdf::MeshJobOptions job;
  std::string frames;  // "A:B"
  std::string bounds;  // "xmin,ymin,zmin,xmax,ymax,zmax"
  std::string depth_noise = tsdf::depthNoiseText(tsdf::TsdfConfig{});  // a,b,z0
  bool quiet = false;
};

double mib(size_t bytes) { return double(bytes) / (1024.0 * 1024.0); }

class TerminalProgress final : public tsdf::MeshObserver {
 public:
  TerminalProgress(const gpu::Context& ctx, bool quiet) : ctx_(ctx), quiet_(quiet) {}
  void started(const io::FrameSource& log, int first, int end) override {
    if (const std::string w = log.cameraWarning(); !w.empty()) std::fprintf(stderr, "vklabel mesh: warning: %s\n", w.c_str());
    std::fprintf(stderr, "vklabel mesh: %s frames %d:%d (%dx%d) on %s\n", log.path().c_str(), first, end,
                 log.camera().intrinsics.width, log.camera().intrinsics.height, ctx_.info().name.c_str());
    t0_ = std::chrono::steady_clock::now();
  }
  bool frameDone(int done, int total) override {
    if (!quiet_ && (done % 10 == 0 || done == total)) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
      std::fprintf(stderr, "\r  frame %d/%d  %.1f fps", done, total, done / s);
      if (done == total) std::fprintf(stderr, "\n");
    }
    return true;
  }
  void extracting() override { std::fprintf(stderr, "vklabel mesh: marching cubes\n"); }

 private:
  const gpu::Context& ctx_;
  bool quiet_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace

void registerMesh(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<MeshOptions>();
  auto object = std::make_shared<MeshObjectOptions>();
  tsdf::TsdfConfig& c = o->job.config;
  CLI::App* sub = app.add_subcommand(
      "mesh",
      "Mesh a scene: integrate the log's depth along the scene's trajectory into a sparse TSDF volume (voxel "
      "blocks on the GPU), then marching cubes with vertex colours. Writes SCENE/mesh.ply (binary PLY, metres, "
      "world frame) and records it in scene.yaml as 'mesh' (docs/meshing.md). With --object NAME, cuts what "
      "stands on the table at --click / --box out of the scene mesh (made first if the scene has none) and adds it "
      "to the object library.");
  sub->add_option("scene", o->job.scene, "Scene folder (with a log and trajectory.txt, e.g. from vklabel fuse)")
      ->required();
  sub->add_option("-o,--out", o->job.out, "Output mesh, .ply or .obj (default SCENE/mesh.ply)");
  addTsdfOptions(*sub, c, o->depth_noise);
  sub->add_option("--bounds", o->bounds, "Integrate only inside xmin,ymin,zmin,xmax,ymax,zmax (metres, world frame)");
  sub->add_option("--frames", o->frames, "Log frames A:B (A..B-1; default: every frame with a pose)");
  sub->add_flag("--quiet", o->quiet, "No progress line");
  addMeshObjectOptions(*sub, object);
  sub->callback([&global, o, object] {
    if (!object->object.empty()) {
      // An object is cut from the scene's mesh; a scene without one is meshed first.
      const scene::Scene scene = scene::loadScene(o->job.scene);
      if (!scene.files.mesh.empty() && std::filesystem::exists(scene.path(scene.files.mesh))) {
        std::fprintf(stderr, "vklabel mesh: cutting '%s' out of %s\n", object->object.c_str(),
                     scene.path(scene.files.mesh).c_str());
        runMeshObject(*object, scene, mesh::loadMesh(scene.path(scene.files.mesh)));
        return;
      }
    }
    tsdf::MeshJobOptions job = o->job;
    if (!o->frames.empty()) render::parseFrameRange(o->frames, &job.first_frame, &job.end_frame);
    tsdf::parseDepthNoise(o->depth_noise, &job.config);
    if (!o->bounds.empty()) job.config.crop = tsdf::parseBounds(o->bounds);
    tsdf::validate(job.config);
    gpu::Context ctx(contextOptions(global));
    TerminalProgress progress(ctx, o->quiet);
    const auto t0 = std::chrono::steady_clock::now();
    const tsdf::MeshResult r = tsdf::meshScene(ctx, job, &progress);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto& n = r.counts;
    if (n.blocks_wanted > n.blocks)
      std::fprintf(stderr, "vklabel mesh: warning: the volume is full (%u blocks wanted, %u held): surface beyond "
                           "them is missing; raise --max-blocks or narrow --bounds / --max-depth\n",
                   n.blocks_wanted, n.blocks);
    if (n.out_of_range)
      std::fprintf(stderr, "vklabel mesh: warning: %u samples lie beyond the volume's reach (+-512 blocks of %.3f m "
                           "round the world origin): use --bounds or a larger --voxel\n",
                   n.out_of_range, job.config.blockSide());
    std::printf("wrote %s: %zu vertices, %zu triangles from %d frames", r.out.c_str(), r.mesh.positions.size(),
                r.mesh.triangles.size(), r.frames);
    if (r.unposed) std::printf(" (%d frames without a pose skipped)", r.unposed);
    std::printf(" in %.1f s\nmemory: %u of %u blocks (%.1f MiB of voxels in use), %.1f MiB on the device\n", s,
                n.blocks, r.capacity, mib(tsdf::voxelBytes(n.blocks)), mib(r.device_bytes));
    if (!object->object.empty()) runMeshObject(*object, scene::loadScene(o->job.scene), r.mesh);
  });
}

}  // namespace vklabel::cli
