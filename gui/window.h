#pragma once
// The desktop window of vklabel-annotate, on a WindowHost: each frame the Annotator's offscreen
// views are copied into a window-sized frame image, ImGui draws the panel over it, and the
// host presents it; screenshots read the same frame image.
#include <string>

#include "core/gpu/context.h"
#include "gui/annotator_options.h"
#include "gui/presenter.h"
#include "gui/replay.h"

namespace vklabel::gui {

// Runs until the window closes, or the replay (when given) ends. Returns the exit status:
// non-zero when a replay event failed or validation reported anything.
int runWindow(gpu::ContextOptions options, const std::string& scene_folder, const AnnotatorOptions& annotator_options,
              int width, int height, PresentMode present, const ReplayScript* replay,
              const std::string& screenshot_dir);

}  // namespace vklabel::gui
