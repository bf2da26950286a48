// vklabel render: labels for every frame of a scene, written as LabelFusion, BOP and COCO
// datasets: the label job (core/render/label_job.h, docs/export.md).
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "core/render/label_job.h"
#include "tools/vklabel/commands.h"
#include "tools/vklabel/gpu_options.h"

namespace vklabel::cli {

namespace {
struct RenderCommandOptions {
  render::LabelJobOptions render;
  std::string formats = "labelfusion,bop,coco";
  std::string frames;  // A:B, empty: all
  std::string pixel_centre = "integer";
  bool times = false;
};

// CPU ms per rendered frame of each stage (thread CPU time summed over the threads).
void printTimes(const exporters::ExportTimes& t, int frames) {
  double total = 0.0;
  std::string line;
  for (int s = 0; s < exporters::ExportTimes::kStages; ++s) {
    const double ms = double(t.ns[size_t(s)]) * 1e-6 / std::max(1, frames);
    total += ms;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%s %.3f", s ? ", " : "", exporters::ExportTimes::name(exporters::ExportTimes::Stage(s)), ms);
    line += buf;
  }
  std::fprintf(stderr, "CPU ms/frame (thread CPU time summed over threads): %s; total %.3f\n", line.c_str(), total);
}
}  // namespace

void registerRender(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<RenderCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "render",
      "Render per-pixel labels and poses for every frame of a scene folder (log, trajectory.txt, objects.yaml) "
      "and write them as LabelFusion, BOP and COCO datasets under SCENE/labels. Re-running after an "
      "interruption writes only the missing frames.");
  sub->add_option("scene", o->render.scene, "Scene folder (scene.yaml)")->required();
  sub->add_option("--format", o->formats, "Comma-separated formats: labelfusion, bop, coco (default all)");
  sub->add_option("--frames", o->frames,
                  "Frame range A:B (0-based, B exclusive; A: to the last frame with a pose, :B from 0); every "
                  "frame in it needs a pose in trajectory.txt (default: the frames with poses)");
  sub->add_option("--delta", o->render.visibility_delta_m,
                  "Visibility tolerance in metres: an object pixel is visible where it is at most this far "
                  "behind the sensor depth (BOP's delta)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--jobs", o->render.jobs, "Log decoding and PNG encoding threads (default: hardware threads)")->check(CLI::Range(1, 256));
  sub->add_option("--out", o->render.out_dir, "Output folder (default SCENE/labels)");
  sub->add_option("--pixel-centre", o->pixel_centre,
                  "Where K puts pixel centres: 'integer' (pixel i at u = i; OpenCV, vklabel) or 'half' (at u = i + "
                  "0.5, as bop_toolkit's renderers: masks match theirs; docs/conventions.md)")
      ->check(CLI::IsMember({"integer", "half"}));
  sub->add_option("--batch", o->render.batch, "Frames per GPU submission")->check(CLI::Range(1, 256));
  sub->add_flag("--times", o->times,
                "Print where the CPU time went per frame (decode, unpack, each PNG kind, COCO RLE, records, writes)");
  sub->callback([&global, o] {
    render::LabelJobOptions& opt = o->render;
    opt.formats = exporters::parseFormats(o->formats);
    opt.pixel_centre = o->pixel_centre == "half" ? render::PixelCentre::Half : render::PixelCentre::Integer;
    if (!o->frames.empty()) render::parseFrameRange(o->frames, &opt.first_frame, &opt.end_frame);
    auto times = std::make_shared<exporters::ExportTimes>();
    if (o->times) opt.times = times.get();
    gpu::Context ctx(contextOptions(global));
    render::LabelJobObserver observer;
    auto camera = std::make_shared<std::string>();
    observer.camera = [camera](const std::string& origin) { *camera = origin; };
    // Printed once the input passed every check, so a bad-input error stays the only line.
    observer.start = [&ctx, &opt, o, camera](const render::LabelJobProgress& p) {
      const unsigned jobs = opt.jobs ? opt.jobs : std::max(1u, std::thread::hardware_concurrency());
      std::fprintf(stderr, "vklabel render: %s, %d frames to render (%s) on %s, %u encode threads\n",
                   o->formats.c_str(), p.todo, camera->c_str(), ctx.info().name.c_str(), jobs);
    };
    observer.warning = [](const std::string& w) { std::fprintf(stderr, "vklabel render: warning: %s\n", w.c_str()); };
    observer.progress = [](const render::LabelJobProgress& p) {
      const double fps = p.elapsed_s > 0 ? p.done / p.elapsed_s : 0.0;
      const double eta = fps > 0 ? (p.todo - p.done) / fps : 0.0;
      std::fprintf(stderr, "\r  frame %d / %d  %.1f frames/s  ETA %.0f s   ", p.done, p.todo, fps, eta);
      if (p.done == p.todo) std::fprintf(stderr, "\n");
    };
    const auto s = render::runLabelJob(ctx, opt, observer);
    if (o->times) printTimes(*times, s.rendered);
    std::printf("wrote %d frames to %s (%d of %d already complete), %.1f s\n", s.rendered, s.out_dir.c_str(),
                s.skipped, s.frames_in_range, s.seconds);
  });
}

}  // namespace vklabel::cli
