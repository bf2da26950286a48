// vklabel convert LOG OUT: any log to an ElasticFusion .klg, or to a plain folder.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "core/io/folder_writer.h"
#include "core/io/frame_source.h"
#include "core/io/klg.h"
#include "core/types/error.h"
#include "tools/vklabel/commands.h"
#include "tools/vklabel/log_options.h"

namespace vklabel::cli {

namespace {

struct ConvertOptions {
  std::string log, out;
  io::LogOptions log_options;
  int start = 0;
  int frames = -1;  // -1 = to the end
  bool keep_jpeg = false;
};

// "\r" updates on a terminal; otherwise (logs, CI) a line per 10%.
class Progress {
 public:
  explicit Progress(size_t total) : total_(total), tty_(::isatty(STDERR_FILENO) != 0) {}
  void update(size_t done) {
    if (tty_) {
      std::fprintf(stderr, "\rconvert: %zu/%zu frames", done, total_);
      if (done == total_) std::fputc('\n', stderr);
    } else if (done == total_ || done * 10 / total_ != (done - 1) * 10 / total_) {
      std::fprintf(stderr, "convert: %zu/%zu frames\n", done, total_);
    }
  }

 private:
  size_t total_;
  bool tty_;
};

template <typename Writer>
void copyFrames(io::FrameSource& src, Writer& writer, size_t start, size_t count) {
  Progress progress(count);
  for (size_t i = 0; i < count; ++i) {
    writer.write(src.read(start + i));
    progress.update(i + 1);
  }
  writer.close();
}

void runConvert(const ConvertOptions& args) {
  auto src = io::openLog(args.log, args.log_options);
  const size_t n = src->size();
  VKL_CHECK(args.start >= 0 && size_t(args.start) < n)
      << "--start " << args.start << " is outside the log (" << n << " frames)";
  const size_t start = size_t(args.start);
  const size_t count = args.frames < 0 ? n - start : std::min(n - start, size_t(args.frames));
  VKL_CHECK(count > 0) << "--frames must be at least 1";

  if (std::filesystem::path(args.out).extension() == ".klg") {
    io::KlgWriterOptions opts;
    opts.keep_jpeg = args.keep_jpeg;
    io::KlgWriter writer(args.out, src->camera(), opts);
    copyFrames(*src, writer, start, count);
  } else {
    VKL_CHECK(!args.keep_jpeg) << "--keep-jpeg applies to .klg output only (a folder always "
                                  "keeps the stored JPEG bytes)";
    io::FolderWriter writer(args.out, src->camera());
    if (const auto gt = src->groundTruth()) writer.setGroundTruth(*gt);
    copyFrames(*src, writer, start, count);
  }
  std::fprintf(stderr, "convert: wrote %zu frames of %s (%s) to %s\n", count, args.log.c_str(),
               io::formatName(src->format()), args.out.c_str());
}

}  // namespace

void registerConvert(CLI::App& app, const GlobalOptions&) {
  auto args = std::make_shared<ConvertOptions>();
  CLI::App* cmd = app.add_subcommand(
      "convert",
      "Convert an RGB-D log to an ElasticFusion .klg (OUT ends in .klg) or a plain folder");
  cmd->add_option("LOG", args->log, "Input log (any format 'vklabel info' reads)")->required();
  cmd->add_option("OUT", args->out,
                  "Output: X.klg (+ X.yaml camera file), or a new folder (camera.yaml, "
                  "depth/, color/, timestamps.txt, groundtruth.txt)")
      ->required();
  cmd->add_option("--start", args->start, "First frame to convert (0-based)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--frames", args->frames, "Number of frames to convert (default: all)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--keep-jpeg", args->keep_jpeg,
                "klg: copy stored JPEG bytes instead of re-encoding them in ElasticFusion's "
                "swapped channel order (lossless; ElasticFusion then needs -f)");
  addLogOptions(*cmd, args->log_options);
  cmd->callback([args] { runConvert(*args); });
}

}  // namespace vklabel::cli
