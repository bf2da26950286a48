#pragma once
// Recording a live stream while it is used (`vklabel record`, `vklabel scan`): a FrameSink whose
// push() only queues; writer threads empty the queue into the file. When the disk cannot keep
// up the queue fills and frames are dropped and counted (with one warning), so capture never
// blocks and a gap in the recording is never silent (docs/capture.md).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "core/capture/frame_stream.h"
#include "core/io/klg.h"
#include "core/types/intrinsics.h"

namespace vklabel::capture {

struct RecorderStats {
  uint64_t written = 0;  // frames in the file
  uint64_t dropped = 0;  // pushed while the queue was full (or after a write failed)
};

class Recorder : public FrameSink {
 public:
  // Waits for the queue to be written, closes the file (it is complete and readable from here)
  // and returns the final counts. Throws vklabel::Error naming the file when a write failed.
  virtual RecorderStats close() = 0;
  virtual RecorderStats stats() const = 0;
  virtual const std::string& path() const = 0;
};

struct RecorderOptions {
  // Frames waiting for the disk at most: 90 = 3 s at 30 Hz, about 140 MB at 640x480.
  size_t queue_frames = 90;
  io::KlgWriterOptions klg;
  // The live stream, for .oni (only an Openni2Stream can write one).
  FrameStream* source = nullptr;
  // Called once, from a capture thread, when the first frame is dropped; null = no message.
  std::function<void(const std::string&)> warn;
};

// By the extension of `path`: ".klg" (io::KlgWriter: depth in mm, bit-identical to a sensor's mm
// depth; colour JPEG as ElasticFusion reads it), ".oni" (OpenNI2's own format, lossless), else a
// plain folder (io::FolderWriter: PNG depth and colour, lossless). Depth frames must match
// `camera`'s size.
std::unique_ptr<Recorder> openRecorder(const std::string& path, const CameraModel& camera,
                                       const RecorderOptions& options = {});

}  // namespace vklabel::capture
