// vklabel info LOG: what a log holds, and proof that its first frame decodes.
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <memory>
#include <string>

#include "core/io/frame_source.h"
#include "tools/vklabel/commands.h"
#include "tools/vklabel/log_options.h"

namespace vklabel::cli {

namespace {

// Shortest text that reads back as the same double (printf's %g would round 1067.487).
std::string num(double v) {
  char buf[64];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

struct InfoOptions {
  std::string log;
  io::LogOptions log_options;
};

void runInfo(const InfoOptions& args) {
  auto src = io::openLog(args.log, args.log_options);
  if (const std::string w = src->cameraWarning(); !w.empty()) std::fprintf(stderr, "vklabel info: warning: %s\n", w.c_str());
  const CameraModel& cam = src->camera();
  const Intrinsics& k = cam.intrinsics;
  const size_t n = src->size();
  std::printf("log:          %s\n", src->path().c_str());
  std::printf("format:       %s\n", io::formatName(src->format()));
  std::printf("frames:       %zu\n", n);
  std::printf("resolution:   %dx%d\n", k.width, k.height);
  std::printf("depth scale:  %s units per metre\n", num(cam.depth_units_per_metre).c_str());
  if (n > 0) {
    const double duration = src->timestamp(n - 1) - src->timestamp(0);
    if (n > 1 && duration > 0)
      std::printf("duration:     %.3f s (%.2f Hz mean, first timestamp %.6f s)\n", duration,
                  double(n - 1) / duration, src->timestamp(0));
    else
      std::printf("duration:     %.3f s (first timestamp %.6f s)\n", duration, src->timestamp(0));
  }
  std::printf("intrinsics:   fx=%s fy=%s cx=%s cy=%s (%s)\n", num(k.fx).c_str(), num(k.fy).c_str(),
              num(k.cx).c_str(), num(k.cy).c_str(), src->cameraOrigin().c_str());
  if (const auto gt = src->groundTruth())
    std::printf("ground truth: %zu poses\n", gt->size());
  else
    std::printf("ground truth: none\n");
  if (n == 0) {
    std::printf("first frame:  (log is empty)\n");
    return;
  }
  const Frame f = src->read(0);
  size_t valid = 0;
  float lo = 0, hi = 0;
  for (float d : f.depth.data) {
    if (d <= 0) continue;
    lo = valid ? std::min(lo, d) : d;
    hi = valid ? std::max(hi, d) : d;
    ++valid;
  }
  const double fraction = f.depth.pixels() ? double(valid) / double(f.depth.pixels()) : 0.0;
  std::printf("first frame:  valid depth %.1f%%, depth range %.3f..%.3f m, colour %s\n",
              100.0 * fraction, double(lo), double(hi),
              f.color.empty() ? "none"
                              : (std::to_string(f.color.width) + "x" +
                                 std::to_string(f.color.height) +
                                 (f.color_stored.codec == StoredImage::Codec::Jpeg ? " (JPEG)" : ""))
                                    .c_str());
}

}  // namespace

void registerInfo(CLI::App& app, const GlobalOptions&) {
  auto args = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "info", "Print an RGB-D log's format, frames, camera and ground truth, and decode frame 0");
  cmd->add_option("LOG", args->log, "Log: a .klg file or a TUM / 7-Scenes / Open3D / plain folder")
      ->required();
  addLogOptions(*cmd, args->log_options);
  cmd->callback([args] { runInfo(*args); });
}

}  // namespace vklabel::cli
