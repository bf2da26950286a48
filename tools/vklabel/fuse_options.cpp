#include "tools/vklabel/fuse_options.h"

#include <limits>

#include <algorithm>

#include "tools/vklabel/log_options.h"

namespace vklabel::cli {

void addFusionOptions(CLI::App* sub, FuseOptions& o) {
  sub->add_option("--start", o.start, "First frame")->check(CLI::NonNegativeNumber);
  sub->add_option("--frames", o.frames, "Number of frames (default: all)")
      ->check(CLI::Range(1, std::numeric_limits<int>::max()));
  sub->add_option("--capacity", o.capacity,
                  "Map capacity in surfels (32 bytes each); when full, no surfels are added (warning)")
      ->check(CLI::Range(1u, fusion::FusionConfig::kMaxCapacity));
  sub->add_option("--depth-cutoff", o.depth_cutoff, "Ignore depth beyond this many metres (ElasticFusion: 3)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--confidence", o.confidence, "Confidence of stable surfels (ElasticFusion: 10)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--rgb-weight", o.rgb_weight,
                  "Weight of the photometric tracking term relative to ICP in the normal equations; 0 = ICP only "
                  "(ElasticFusion: ICP weight 10, i.e. 0.01)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--active-window", o.active_window,
                  "Surfels updated within this many frames are active: predicted for tracking and fused "
                  "(ElasticFusion: 200)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--downsample", o.downsample, "Fuse at 1/N resolution (2: 640x480 -> 320x240)")
      ->check(CLI::Range(1, 8));
  sub->add_flag("--no-loop-closure", o.no_loop_closure,
                "No local/global loop closure (the map is never deformed; ElasticFusion's -nc)");
  sub->add_flag("--no-relocalisation", o.no_relocalisation,
                "Lost frames do not try to relocalise against the fern keyframes");
  sub->add_flag("--quiet", o.quiet, "No progress line on the terminal (warnings and lost frames still print)");
  std::string names;
  for (const auto& n : fusion::parameterNames())
    names += (names.empty() ? "" : ", ") + n + " (" + fusion::parameterValue(fusion::FusionConfig{}, n) + ")";
  sub->add_option("--set", o.set,
                  "Set any fusion parameter, NAME=VALUE (repeatable; applied after the flags above). Each is "
                  "documented with ElasticFusion's default in core/fusion/fusion_config.h. Names (defaults): " +
                      names)
      ->allow_extra_args(false);
  addLogOptions(*sub, o.log_options);
}

void addRefineOptions(CLI::App* sub, FuseOptions& o) {
  sub->add_flag("--refine-poses,!--no-refine-poses", o.refine_poses,
                "After fusing, track every fused frame once more against the finished map (at the fused "
                "resolution, without fusing) and write those poses, each then agreeing with the final map; a frame "
                "that fails the tracking gates keeps its fused pose. Costs about one tracking per frame. Off by "
                "default: on synthetic scenes it did not raise label IoU (docs/fusion.md, 'Pose refinement')")
      ->capture_default_str();
  sub->add_option("--refine-iterations", o.refine_iterations,
                  "Gauss-Newton iterations of the refinement at the finest pyramid level")
      ->check(CLI::Range(1, 200))
      ->capture_default_str();
}

fusion::RefineOptions refineOptionsFor(const FuseOptions& o) {
  fusion::RefineOptions r;
  r.icp_iterations[0] = o.refine_iterations;
  return r;
}

fusion::FusionConfig configFor(const FuseOptions& o, void (*scenario)(fusion::FusionConfig&)) {
  fusion::FusionConfig c;
  c.capacity = o.capacity;
  c.depth_cutoff_m = o.depth_cutoff;
  c.confidence_threshold = o.confidence;
  c.rgb_weight = o.rgb_weight;
  c.active_window = o.active_window;
  c.unstable_window = std::min(c.unstable_window, o.active_window);
  c.loop_closure = !o.no_loop_closure;
  c.relocalisation = !o.no_relocalisation;
  if (scenario) scenario(c);
  for (const auto& a : o.set) fusion::setParameter(c, a);
  return c;
}

}  // namespace vklabel::cli
