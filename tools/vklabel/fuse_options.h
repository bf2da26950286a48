#pragma once
// The fusion flags `fuse`, `bench fuse` and `bench loop` share, and the FusionConfig they give.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "core/fusion/fusion_config.h"
#include "core/fusion/refine_poses.h"
#include "core/io/frame_source.h"

namespace vklabel::cli {

struct FuseOptions {
  std::string log, scene;
  std::string library;  // fuse --library: object_data.yaml recorded in scene.yaml
  io::LogOptions log_options;
  int start = 0, frames = -1;
  uint32_t capacity = 4000000;
  float depth_cutoff = 3.0f;
  float confidence = 10.0f;
  float rgb_weight = fusion::FusionConfig{}.rgb_weight;
  uint32_t active_window = fusion::FusionConfig{}.active_window;
  bool quiet = false;
  int downsample = 1;
  bool no_loop_closure = false, no_relocalisation = false;
  std::vector<std::string> set;  // NAME=VALUE, applied last
  // The final pass against the finished map (`fuse`, `bench fuse`; docs/fusion.md).
  bool refine_poses = false;
  int refine_iterations = fusion::RefineOptions{}.icp_iterations[0];
};

// Adds the frame range, the fusion flags, --set and the log flags to `sub`, storing into `o`
// (which must outlive parsing).
void addFusionOptions(CLI::App* sub, FuseOptions& o);

// --refine-poses / --no-refine-poses and --refine-iterations (`fuse`, `bench fuse`).
void addRefineOptions(CLI::App* sub, FuseOptions& o);
fusion::RefineOptions refineOptionsFor(const FuseOptions& o);

// The flags, then `scenario` (a sequence's own settings), then --set, which wins over both.
fusion::FusionConfig configFor(const FuseOptions& o, void (*scenario)(fusion::FusionConfig&) = nullptr);

}  // namespace vklabel::cli
