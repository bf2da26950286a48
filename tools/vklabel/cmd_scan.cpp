// vklabel scan [URI|LOG] -o SCENE: live fusion of a stream (a log replayed as a sensor) into a
// scene folder, in a window (gui/scan_window.h) or headless with status lines on stdout.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "core/capture/log_replay.h"
#include "core/capture/openni2_stream.h"
#include "core/capture/recorder.h"
#include "core/fusion/fuse_job.h"
#include "core/fusion/scan_stats.h"
#include "core/io/files.h"
#include "core/mesh/object_library.h"
#include "core/util/interrupt.h"
#include "gui/replay.h"
#include "gui/scan_window.h"
#include "tools/vklabel/commands.h"
#include "tools/vklabel/fuse_options.h"
#include "tools/vklabel/gpu_options.h"

namespace vklabel::cli {

namespace {

namespace fs = std::filesystem;

struct ScanOptions : FuseOptions {
  bool headless = false, realtime = false, close_at_end = false;
  double rate = 0;
  double status_every = 1.0;
  std::string stats_json;
  std::string replay, screenshot_dir;
  std::string record;  // the recording of what was scanned; empty = none for a log, SCENE/log.klg for a sensor
  int width = 1280, height = 800;
  std::string present = "auto";
};

// A log on disk is replayed; "first", a .oni recording or anything else that is not on disk names
// an OpenNI2 sensor (`vklabel devices --sensors`).
bool namesSensor(const std::string& source) {
  return source == "first" || fs::path(source).extension() == ".oni" || !fs::exists(source);
}

std::unique_ptr<capture::FrameStream> openStream(const ScanOptions& o) {
  if (namesSensor(o.log)) {
    try {
      return std::make_unique<capture::Openni2Stream>(capture::Openni2Options{
          .uri = o.log == "first" ? "" : o.log, .camera_file = o.log_options.camera_file});
    } catch (const Error& e) {
      VKL_FAIL() << "'" << o.log << "' is not a log on disk, so it names a sensor, and the sensor did not open: "
                 << e.what() << " ('vklabel devices --sensors' lists the sensors; a log is a TUM, 7-Scenes, Open3D "
                 << "or plain folder, or a .klg file)";
    }
  }
  auto log = io::openLog(o.log, o.log_options);
  if (const std::string w = log->cameraWarning(); !w.empty()) std::fprintf(stderr, "vklabel scan: warning: %s\n", w.c_str());
  VKL_CHECK(size_t(o.start) < log->size())
      << log->path() << ": --start " << o.start << " but the log has " << log->size() << " frames";
  VKL_CHECK(o.frames > 0 || o.frames == -1)
      << "--frames " << o.frames << ": expected a positive number of frames (leave it out for the whole log)";
  VKL_CHECK(o.rate == 0 || o.realtime) << "--rate " << o.rate << " paces a real-time replay: add --realtime";
  capture::LogReplayOptions r;
  r.first = size_t(o.start);
  if (o.frames > 0) r.end = size_t(o.start) + size_t(o.frames);
  r.realtime = o.realtime;
  r.rate_hz = o.rate;
  return std::make_unique<capture::LogReplay>(std::move(log), r);
}

// Headless: a status line on stdout every status_every seconds, and one for every change of
// tracking state and every loop event.
class StatusLines final : public fusion::FuseObserver {
 public:
  explicit StatusLines(const ScanOptions& o) : o_(o) {}
  void streamProgress(const fusion::StreamProgress& p) override {
    stats_.add(p);
    const auto now = std::chrono::steady_clock::now();
    const bool changed = p.result.status != last_status_ || p.result.loop.kind != fusion::LoopKind::None;
    last_status_ = p.result.status;
    if (p.result.loop.kind != fusion::LoopKind::None) std::printf("loop %s\n", stats_.lastLoop().c_str());
    if (changed || (!o_.quiet && now - last_line_ >= std::chrono::duration<double>(o_.status_every))) {
      std::printf("%s\n", stats_.statusLine().c_str());
      std::fflush(stdout);
      last_line_ = now;
    }
  }
  // Ctrl-C or SIGTERM (util::InterruptScope): the job stops after the frame in progress and saves what exists.
  bool frameDone(const fusion::FrameResult&, int, int) override { return util::interruptSignal() == 0; }
  const fusion::ScanStats& stats() const { return stats_; }

 private:
  const ScanOptions& o_;
  fusion::ScanStats stats_;
  fusion::TrackingStatus last_status_ = fusion::TrackingStatus::First;
  std::chrono::steady_clock::time_point last_line_{};
};

void printSummary(const ScanOptions& o, const fusion::FuseResult& r, const capture::FrameStream& stream) {
  std::printf("scanned %s into %s: %zu frames fused of %llu delivered, %zu skipped (fusion behind or paused; "
              "interpolated in trajectory.txt, 'skipped' in fusion_log.csv), %llu dropped by the source, %d lost, "
              "%d loop closures; map.ply %zu surfels\n",
              stream.describe().c_str(), o.scene.c_str(), r.fused, (unsigned long long)r.stream.received,
              r.skipped, (unsigned long long)r.stream.lost, r.lost, r.loops, r.surfels);
}

void writeStats(const std::string& path, const std::string& json) {
  if (path.empty()) return;
  io::writeFileAtomic(path, json.data(), json.size());
  std::fprintf(stderr, "vklabel scan: statistics in %s\n", path.c_str());
}

void scan(const GlobalOptions& global, const ScanOptions& o) {
  const std::string library = o.library.empty() ? "" : mesh::libraryFile(o.library);
  if (!library.empty()) mesh::ObjectLibrary::load(library);
  std::optional<gui::ReplayScript> replay;
  if (!o.replay.empty()) replay = gui::readReplay(o.replay);
  VKL_CHECK(!o.headless || !replay) << "--replay drives the window: leave out --headless";
  std::unique_ptr<capture::FrameStream> stream = openStream(o);
  // A sensor's scene needs its frames on disk: recorded to SCENE/log.klg unless --record says
  // where. The recorder receives every frame the stream delivers, the skipped ones too.
  std::string record = o.record;
  if (record.empty() && namesSensor(o.log)) record = (fs::path(o.scene) / "log.klg").string();
  std::unique_ptr<capture::Recorder> recorder;
  if (!record.empty()) {
    if (const fs::path parent = fs::path(record).parent_path(); !parent.empty()) fs::create_directories(parent);
    recorder = capture::openRecorder(
        record, stream->camera(),
        {.source = stream.get(),
         .warn = [](const std::string& w) { std::fprintf(stderr, "vklabel scan: warning: %s\n", w.c_str()); }});
    std::fprintf(stderr, "vklabel scan: recording to %s\n", record.c_str());
  }
  const auto closeRecording = [&] {
    if (!recorder) return;
    const capture::RecorderStats r = recorder->close();
    std::printf("recorded %llu frames to %s, %llu dropped (the disk could not keep up)\n",
                (unsigned long long)r.written, record.c_str(), (unsigned long long)r.dropped);
  };
  const fusion::StreamJobOptions job{.log = record.empty() ? o.log : record,
                                     .scene = o.scene,
                                     .library = library,
                                     .downsample = o.downsample,
                                     .expected_frames = -1,
                                     .config = configFor(o)};
  std::fprintf(stderr, "vklabel scan: %s -> %s\n", stream->describe().c_str(), o.scene.c_str());
  if (o.headless) {
    gpu::Context ctx(contextOptions(global));
    StatusLines lines(o);
    const util::InterruptScope interrupt;
    fusion::FuseResult r;
    try {
      r = fusion::fuseStream(ctx, *stream, job, &lines, recorder.get());
    } catch (const Error&) {
      closeRecording();  // a sensor that failed mid-scan: the frames so far stay recorded, beside the scene so far
      throw;
    }
    closeRecording();
    std::printf("%s\n", lines.stats().statusLine().c_str());  // the last frame's
    printSummary(o, r, *stream);
    writeStats(o.stats_json, lines.stats().json());
    return;
  }
  gui::ScanWindowOptions w;
  w.width = replay ? replay->width : o.width;
  w.height = replay ? replay->height : o.height;
  w.replay = replay ? &*replay : nullptr;
  w.screenshot_dir = o.screenshot_dir;
  w.close_at_end = o.close_at_end;
  w.present = gui::presentModeNames().at(o.present);
  const gui::ScanWindowResult r = gui::runScanWindow(contextOptions(global), *stream, job, recorder.get(), w);
  closeRecording();
  if (r.fused) printSummary(o, *r.fused, *stream);
  writeStats(o.stats_json, r.stats_json);
  VKL_CHECK(r.status == 0) << "the scan window failed (see the messages above)";
}

}  // namespace

void registerScan(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<ScanOptions>();
  CLI::App* sub = app.add_subcommand(
      "scan",
      "Live surfel fusion of a stream into a scene folder (the files `vklabel fuse` writes), in a window showing the "
      "map as it grows, or --headless with status lines on stdout. A log on disk is replayed as a sensor: with "
      "--realtime at its timestamps, skipping frames when fusion falls behind (listed as 'skipped' in "
      "fusion_log.csv, their poses interpolated in trajectory.txt); without it every frame is fused. "
      "Keys: Space pause, R reset, S save, F follow/orbit, Escape stop (docs/capture.md). Ctrl-C saves what exists.");
  sub->add_option("source", o->log,
                  "A log (any format `vklabel info` reads), or an OpenNI2 sensor: 'first', a URI from "
                  "'vklabel devices --sensors', or a .oni recording")
      ->required();
  sub->add_option("-o,--out", o->scene, "Scene folder to write")->required();
  CLI::Option* headless = sub->add_flag("--headless", o->headless, "No window: status lines on stdout");
  sub->add_option("--record", o->record,
                  "Record every frame the stream delivers to X.klg, X.oni (sensors) or a folder; the scene's log is "
                  "then the recording (default: SCENE/log.klg for a sensor, none for a log)");
  sub->add_flag("--realtime", o->realtime,
                "Replay the log at its timestamps, as a sensor: frames fusion is too slow for are skipped");
  sub->add_option("--rate", o->rate, "With --realtime: replay at this many frames per second (default: at the log's timestamps)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--status-every", o->status_every, "Headless: seconds between status lines")
      ->check(CLI::PositiveNumber);
  sub->add_option("--stats-json", o->stats_json,
                  "Write the run's statistics (skipped, dropped, latency p50/p99, fps; view fps with the window) "
                  "to this JSON file");
  sub->add_option("--library", o->library,
                  "Object library (object_data.yaml or its folder) to record in scene.yaml; default: keep the scene's");
  sub->add_option("--window-size", [o](const CLI::results_t& r) {
        o->width = std::stoi(r.at(0)), o->height = std::stoi(r.at(1));
        return o->width >= 320 && o->height >= 240;
      }, "Window width and height in pixels (default 1280 800)")->expected(2);
  sub->add_flag("--close-at-end", o->close_at_end,
                "Close the window when the stream ends (benchmarks, scripts); default: keep it open until Escape");
  sub->add_option("--present", o->present, gui::kPresentHelp)
      ->check(CLI::IsMember(gui::presentModeNames()))
      ->excludes(headless);
  sub->add_option("--replay", o->replay, "Replay file of keys and waits for the window (docs/capture.md)");
  sub->add_option("--screenshot-dir", o->screenshot_dir, "Where the replay's screenshots go");
  addFusionOptions(sub, *o);
  sub->callback([&global, o] { scan(global, *o); });
}

}  // namespace vklabel::cli
