// Peers run in the same benchmark run as vklabel (bench render --pyrender, bench fuse --open3d),
// so both see the same machine: this one is shared, and its speed drifts by tens of percent.
#pragma once

#include <string>

namespace vklabel::cli {

// /proc/loadavg's first three fields and the hardware threads, to print beside a measurement.
std::string loadAverage();

// Runs `cmd` (a shell command line, stderr merged), echoing each line indented under `name`, and
// returns the number of the first line that `scan_format` (an sscanf format with one %lf)
// matches. Fails, naming the command, when it cannot start, exits non-zero or prints no match.
double runPeer(const std::string& name, const std::string& cmd, const char* scan_format);

}  // namespace vklabel::cli
