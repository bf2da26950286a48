// vklabel fuse LOG -o SCENE: the fuse job (core/fusion/fuse_job.h) with progress on the terminal.
#include <chrono>
#include <cstdio>
#include <memory>

#include "core/fusion/fuse_job.h"
#include "core/mesh/object_library.h"
#include "core/types/error.h"
#include "core/util/interrupt.h"
#include "tools/vklabel/commands.h"
#include "tools/vklabel/fuse_options.h"
#include "tools/vklabel/gpu_options.h"

namespace vklabel::cli {

namespace {

// Loop closures, a full map, lost frames and a progress line on stderr.
class TerminalProgress final : public fusion::FuseObserver {
 public:
  TerminalProgress(const FuseOptions& o, const gpu::Context& ctx) : o_(o), ctx_(ctx) {}

  void logOpened(const io::FrameSource& log) override {
    source_ = std::string(io::formatName(log.format())) + " log, camera: " + log.cameraOrigin();
    if (const std::string w = log.cameraWarning(); !w.empty())
      std::fprintf(stderr, "vklabel fuse: warning: %s\n", w.c_str());
  }

  void started(size_t log_frames, const Intrinsics& K) override {
    std::fprintf(stderr, "vklabel fuse: %s (%s, %zu frames, %dx%d) on %s\n", o_.log.c_str(), source_.c_str(),
                 log_frames, K.width, K.height, ctx_.info().name.c_str());
    t0_ = std::chrono::steady_clock::now();
  }

  bool frameDone(const fusion::FrameResult& r, int done, int total) override {
    lost_ += r.status == fusion::TrackingStatus::Lost;
    const bool loop = r.loop.kind != fusion::LoopKind::None;
    loops_ += loop;
    if (loop)
      std::fprintf(stderr, "\nvklabel fuse: frame %d: %s loop closure (%s, correction %.1f mm / %.2f deg, %.0f ms)\n",
                   r.index, fusion::loopKindName(r.loop.kind), r.loop.deformed ? "map deformed" : "models agreed",
                   1e3 * r.loop.correction_m, r.loop.correction_deg, r.loop.ms);
    if (r.map_full && !warned_full_) {
      std::fprintf(stderr, "\nvklabel fuse: warning: map full at frame %d (%u surfels): no new surfels are added; "
                           "raise --capacity\n", r.index, r.surfels);
      warned_full_ = true;
    }
    if (r.status == fusion::TrackingStatus::Lost)
      std::fprintf(stderr, "\nvklabel fuse: frame %d lost (%s): not fused\n", r.index, r.lost_reason.c_str());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    if (!o_.quiet && (done % 10 == 0 || done == total))
      std::fprintf(stderr, "\r  frame %d/%d  %.1f fps  %u surfels  %d lost  %d loops", done, total, done / s,
                   r.surfels, lost_, loops_);
    return util::interruptSignal() == 0;  // Ctrl-C or SIGTERM: the job stops and saves what exists
  }

  bool refineDone(const fusion::PoseRefinement& r, int done, int total) override {
    if (done == 1) {
      std::fprintf(stderr, "\n");
      t0_ = std::chrono::steady_clock::now();
    }
    kept_ += !r.refined;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    if (!o_.quiet && (done % 10 == 0 || done == total))
      std::fprintf(stderr, "\r  refining poses: frame %d/%d  %.1f fps  %d kept their fused pose", done, total,
                   done / s, kept_);
    return util::interruptSignal() == 0;
  }

 private:
  const FuseOptions& o_;
  const gpu::Context& ctx_;
  std::string source_;  // the log's format and camera origin
  std::chrono::steady_clock::time_point t0_;
  int lost_ = 0, loops_ = 0, kept_ = 0;
  bool warned_full_ = false;
};

void fuse(const GlobalOptions& global, const FuseOptions& o) {
  // Checked before fusing, which takes minutes: a bad library fails now.
  const std::string library = o.library.empty() ? "" : mesh::libraryFile(o.library);
  if (!library.empty()) mesh::ObjectLibrary::load(library);
  gpu::Context ctx(contextOptions(global));
  TerminalProgress progress(o, ctx);
  const util::InterruptScope interrupt;
  const fusion::FuseResult r = fusion::fuseLog(ctx,
                                               {.log = o.log,
                                                .log_options = o.log_options,
                                                .scene = o.scene,
                                                .library = library,
                                                .start = o.start,
                                                .frames = o.frames,
                                                .downsample = o.downsample,
                                                .config = configFor(o),
                                               .refine_poses = o.refine_poses,
                                               .refine = refineOptionsFor(o)},
                                               &progress);
  std::fprintf(stderr, "\n");
  if (r.first_frame > o.start)
    std::fprintf(stderr, "vklabel fuse: frames %d:%d have no depth: the map starts at frame %d\n", o.start,
                 r.first_frame, r.first_frame);
  // The range in `render --frames` syntax: render renders exactly these frames of the log.
  std::printf("fused %zu frames (frames %d:%zu of the log's %zu; %d lost, %d loop closures) into %s: trajectory.txt, "
              "map.ply (%zu surfels), fusion_log.csv\n", r.frames, r.first_frame, size_t(r.first_frame) + r.frames,
              r.log_frames, r.lost, r.loops, o.scene.c_str(), r.surfels);
  if (r.refined_poses)
    std::printf("refined %zu poses against the final map (mean correction %.2f mm, %.0f ms per frame); %zu failed the "
                "tracking gates and keep their fused pose (fusion_log.csv: refine)\n",
                r.refined, 1e3 * r.refine_mean_correction_m, r.refine_ms_per_frame, r.refine_kept);
  VKL_CHECK(!r.stopped) << "interrupted (" << util::signalName(util::interruptSignal()) << "): " << o.scene
                        << " holds the " << r.frames << " frames fused so far; run fuse again for the whole range";
  if (!library.empty()) std::printf("scene.yaml: library %s\n", library.c_str());
}

}  // namespace

void registerFuse(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<FuseOptions>();
  CLI::App* sub = app.add_subcommand(
      "fuse",
      "Dense surfel fusion (ElasticFusion-style, Vulkan compute) of an RGB-D log into a scene folder: "
      "trajectory.txt (TUM, T_world_camera per frame, world = first camera; lost frames keep the last pose and "
      "are marked lost in fusion_log.csv), map.ply (surfels: position, normal, colour, radius, confidence), "
      "fusion_log.csv (per-frame residual, inliers, surfels, status, loop-closure events). Loop closure deforms "
      "the map and the trajectory; trajectory.txt is the corrected one. The scene's files are replaced as one unit "
      "(docs/reliability.md): an error at frame N, Ctrl-C or SIGTERM saves the frames fused so far and exits 1; a "
      "kill leaves the previous scene.");
  sub->add_option("log", o->log, "RGB-D log (any format `vklabel info` reads)")->required();
  sub->add_option("-o,--out", o->scene, "Scene folder to write")->required();
  sub->add_option("--library", o->library,
                  "Object library (object_data.yaml or its folder; see 'vklabel library') to record in scene.yaml, "
                  "so 'align' can run next; default: keep the scene's");
  addFusionOptions(sub, *o);
  addRefineOptions(sub, *o);
  sub->callback([&global, o] { fuse(global, *o); });
}

}  // namespace vklabel::cli
