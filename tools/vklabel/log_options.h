#pragma once
// Flags shared by every subcommand that reads an RGB-D log: an explicit camera file and single
// overrides of what the log's camera file (or its format default) says.
#include <CLI/CLI.hpp>

#include "core/io/frame_source.h"

namespace vklabel::cli {

// Adds --camera, --width, --height, --fx, --fy, --cx, --cy, --depth-scale and --fps to `cmd`,
// storing into `options` (which must outlive parsing).
void addLogOptions(CLI::App& cmd, io::LogOptions& options);

}  // namespace vklabel::cli
