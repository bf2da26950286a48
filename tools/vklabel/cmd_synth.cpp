// vklabel synth: synthetic RGB-D scenes with exact ground truth (core/synth).
#include <cstdio>
#include <memory>
#include <string>

#include "core/synth/synth.h"
#include "tools/vklabel/commands.h"
#include "tools/vklabel/gpu_options.h"

namespace vklabel::cli {

namespace {
struct SynthOptions {
  synth::SynthConfig config;
  std::string out, path = "handheld";
  int width = 640, height = 480;
  double fx = 0;  // 0: 525 * width / 640
};
}  // namespace

void registerSynth(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<SynthOptions>();
  CLI::App* sub = app.add_subcommand(
      "synth",
      "Generate a synthetic RGB-D scene: YCB meshes on a textured table in a textured room, a smooth camera "
      "path, Kinect-like depth noise. Writes OUT/log (TUM RGB-D folder), OUT/scene.yaml, trajectory.txt, "
      "objects.yaml (ground truth) and OUT/gt/ label and exact depth images. Deterministic from --seed.");
  sub->add_option("out", o->out, "Output scene folder (must not exist or be empty)")->required();
  sub->add_option("--models", o->config.models_dir, "Folder of <object>/textured.obj meshes (e.g. ../shared/data/ycb-models)")
      ->required();
  sub->add_option("--objects", o->config.objects, "Object names to place (default: --num-objects random ones)");
  sub->add_option("--num-objects", o->config.num_objects, "Number of random objects when --objects is not given")
      ->check(CLI::Range(1, 21));
  sub->add_option("--frames", o->config.frames, "Frames to render")->check(CLI::Range(1, 100000));
  sub->add_option("--fps", o->config.fps, "Frame rate (timestamps)")->check(CLI::PositiveNumber);
  sub->add_option("--width", o->width, "Image width")->check(CLI::Range(16, 4096));
  sub->add_option("--height", o->height, "Image height")->check(CLI::Range(16, 4096));
  sub->add_option("--fx", o->fx, "Focal length in pixels (default 525 * width / 640; fy = fx)");
  sub->add_option("--path", o->path, "Camera path: handheld (smooth orbit with hand wobble) or robot (raster scan)")
      ->check(CLI::IsMember({"handheld", "robot"}));
  sub->add_option("--orbit-degrees", o->config.orbit_degrees, "Azimuth swept by the path");
  sub->add_option("--radius", o->config.orbit_radius_m, "Camera distance from the table centre, metres");
  sub->add_flag("!--no-noise", o->config.noise.enabled, "Exact depth and colour (no sensor model)");
  sub->add_option("--motion-blur", o->config.motion_blur_samples, "Sub-frame renders averaged per colour frame (1 = off)")
      ->check(CLI::Range(1, 64));
  sub->add_option("--seed", o->config.seed, "Random seed (layout, path, noise)");
  sub->callback([&global, o] {
    synth::SynthConfig& cfg = o->config;
    const int width = o->width, height = o->height;
    const std::string& out = o->out;
    cfg.intrinsics.width = width;
    cfg.intrinsics.height = height;
    cfg.intrinsics.fx = cfg.intrinsics.fy = o->fx > 0 ? o->fx : 525.0 * width / 640.0;
    cfg.intrinsics.cx = (width - 1) / 2.0;
    cfg.intrinsics.cy = (height - 1) / 2.0;
    cfg.path = o->path == "robot" ? synth::PathKind::RobotScan : synth::PathKind::HandHeld;
    gpu::Context ctx(contextOptions(global));
    std::fprintf(stderr, "vklabel synth: %d frames at %dx%d on %s\n", cfg.frames, width, height, ctx.info().name.c_str());
    synth::generate(ctx, cfg, out, [](int done, int total) {
      if (done == total || done % 10 == 0) std::fprintf(stderr, "\r  frame %d / %d", done, total);
      if (done == total) std::fprintf(stderr, "\n");
    });
    std::printf("wrote %s (log: %s/log, ground truth: trajectory.txt, objects.yaml, gt/)\n", out.c_str(), out.c_str());
  });
}

}  // namespace vklabel::cli
