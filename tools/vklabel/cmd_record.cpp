// vklabel record URI OUT: an OpenNI2 sensor (or a .oni recording) to a .klg, a folder or a .oni,
// through the recorder's queue (core/capture/recorder.h), with progress and drop counts.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "core/capture/openni2_stream.h"
#include "core/capture/recorder.h"
#include "core/types/error.h"
#include "core/util/interrupt.h"
#include "tools/vklabel/commands.h"

namespace vklabel::cli {

namespace {

struct RecordOptions {
  std::string uri, out;
  capture::Openni2Options sensor;
  uint64_t frames = 0;  // 0 = until Ctrl-C
  double seconds = 0;   // 0 = until Ctrl-C
  size_t queue = capture::RecorderOptions{}.queue_frames;
};

// Passes the first `limit` frames (0 = all) to the recorder, so --frames is exact whatever the
// consumer of next() keeps up with.
class LimitSink final : public capture::FrameSink {
 public:
  LimitSink(capture::Recorder& recorder, uint64_t limit) : recorder_(recorder), limit_(limit) {}
  void push(const capture::StreamFrame& frame) override {
    if (limit_ && passed_ >= limit_) return;
    recorder_.push(frame);
    ++passed_;
  }
  bool full() const { return limit_ && passed_ >= limit_; }

 private:
  capture::Recorder& recorder_;
  uint64_t limit_;
  std::atomic<uint64_t> passed_{0};
};

void printProgress(const capture::Recorder& rec, const capture::FrameStream& stream, double s,
                   bool final) {
  const capture::RecorderStats r = rec.stats();
  const capture::StreamStats st = stream.stats();
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  std::fprintf(stderr, "%srecord: %llu frames written in %.1f s, %llu dropped (disk), %llu lost (device)%s",
               tty && !final ? "\r" : "", (unsigned long long)r.written, s,
               (unsigned long long)r.dropped, (unsigned long long)st.lost, tty && !final ? "" : "\n");
}

void runRecord(const RecordOptions& o) {
  capture::Openni2Options sensor = o.sensor;
  sensor.uri = o.uri == "first" ? "" : o.uri;
  capture::Openni2Stream stream(sensor);
  std::fprintf(stderr, "record: %s -> %s\n", stream.describe().c_str(), o.out.c_str());

  capture::RecorderOptions ro;
  ro.queue_frames = o.queue;
  ro.source = &stream;
  ro.warn = [](const std::string& w) { std::fprintf(stderr, "\nrecord: warning: %s\n", w.c_str()); };
  auto recorder = capture::openRecorder(o.out, stream.camera(), ro);
  LimitSink sink(*recorder, o.frames);
  stream.attach(&sink);
  // Ctrl-C or SIGTERM: the recording stops after the frame in progress and is closed.
  std::optional<util::InterruptScope> interrupt(std::in_place);

  const auto t0 = capture::Clock::now();
  auto last_print = t0;
  auto elapsed = [&] { return std::chrono::duration<double>(capture::Clock::now() - t0).count(); };
  std::string failure;
  try {
    while (util::interruptSignal() == 0 && !sink.full() && !(o.seconds > 0 && elapsed() >= o.seconds)) {
      if (!stream.next()) break;  // a recording played to its end
      if (capture::Clock::now() - last_print >= std::chrono::seconds(1)) {
        printProgress(*recorder, stream, elapsed(), false);
        last_print = capture::Clock::now();
      }
    }
  } catch (const Error& e) {
    failure = e.what();
  }
  stream.attach(nullptr);
  stream.stop();
  interrupt.reset();
  const capture::RecorderStats r = recorder->close();
  printProgress(*recorder, stream, elapsed(), true);
  if (r.dropped > 0)
    std::fprintf(stderr, "record: warning: %llu frames are missing from %s: the disk could not keep "
                         "up (docs/capture.md: a faster disk, or record to .klg)\n",
                 (unsigned long long)r.dropped, o.out.c_str());
  VKL_CHECK(failure.empty()) << failure << "; the " << r.written << " frames recorded before are in "
                             << o.out << " (closed and readable)";
}

}  // namespace

void registerRecord(CLI::App& app, const GlobalOptions&) {
  auto args = std::make_shared<RecordOptions>();
  CLI::App* cmd = app.add_subcommand(
      "record", "Record an OpenNI2 sensor to a .klg, a plain folder or a .oni (Ctrl-C stops)");
  cmd->add_option("URI", args->uri,
                  "Sensor URI from 'vklabel devices --sensors', 'first' for the first sensor, or "
                  "a .oni recording")
      ->required();
  cmd->add_option("OUT", args->out,
                  "Output: X.klg (+ X.yaml camera file; colour JPEG), X.oni (OpenNI2 devices "
                  "only), or a new folder (PNG depth and colour, lossless)")
      ->required();
  cmd->add_option("--frames", args->frames, "Stop after this many frames (0 = until Ctrl-C)")
      ->capture_default_str();
  cmd->add_option("--seconds", args->seconds, "Stop after this many seconds (0 = until Ctrl-C)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_option("--width", args->sensor.width, "Depth and colour width")->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--height", args->sensor.height, "Depth and colour height")->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--fps", args->sensor.fps, "Frame rate")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--camera", args->sensor.camera_file,
                  "Camera file with the sensor's calibration (default: intrinsics from the "
                  "device's fields of view)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--queue", args->queue,
                  "Frames the recorder holds while the disk is behind; beyond, frames are dropped "
                  "and counted")
      ->capture_default_str()->check(CLI::PositiveNumber);
  cmd->callback([args] { runRecord(*args); });
}

}  // namespace vklabel::cli
