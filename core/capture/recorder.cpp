#include "core/capture/recorder.h"

#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>
#include <utility>

#include "core/capture/openni2_stream.h"
#include "core/io/folder_writer.h"
#include "core/types/error.h"

namespace vklabel::capture {

namespace {

// One writer thread per file: .klg and the folder are written in frame order, and one thread
// keeps up with 30 Hz at 640x480; the queue absorbs the disk's stalls.
template <typename Writer>
class QueuedRecorder final : public Recorder {
 public:
  QueuedRecorder(std::string path, std::unique_ptr<Writer> writer, const RecorderOptions& options)
      : path_(std::move(path)),
        writer_(std::move(writer)),
        capacity_(options.queue_frames),
        warn_(options.warn),
        thread_([this] { run(); }) {}

  ~QueuedRecorder() override {
    // Without close() (an error on the way): stop the thread; the writer removes its partial file.
    finish();
  }

  void push(const StreamFrame& frame) override {
    std::string warning;
    {
      std::lock_guard lock(mutex_);
      if (closing_) return;
      if (queue_.size() >= capacity_ || error_) {
        if (stats_.dropped++ == 0 && !error_)
          warning = path_ + ": the disk cannot keep up: frame " +
                    std::to_string(frame.frame.index) + " dropped from the recording (queue of " +
                    std::to_string(capacity_) + " frames full); drops are counted";
      } else {
        Frame f = frame.frame;
        queue_.push_back(std::move(f));
      }
    }
    queued_.notify_one();
    if (!warning.empty() && warn_) warn_(warning);
  }

  RecorderStats close() override {
    finish();
    std::lock_guard lock(mutex_);
    if (error_) std::rethrow_exception(error_);
    if (!closed_) {
      closed_ = true;
      writer_->close();
    }
    return stats_;
  }

  RecorderStats stats() const override {
    std::lock_guard lock(mutex_);
    return stats_;
  }
  const std::string& path() const override { return path_; }

 private:
  void finish() {
    {
      std::lock_guard lock(mutex_);
      closing_ = true;
    }
    queued_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

  void run() {
    std::unique_lock lock(mutex_);
    for (;;) {
      queued_.wait(lock, [&] { return !queue_.empty() || closing_; });
      if (queue_.empty()) return;  // closing and drained
      Frame frame = std::move(queue_.front());
      queue_.pop_front();
      if (error_) {
        ++stats_.dropped;
        continue;
      }
      lock.unlock();
      std::exception_ptr error;
      try {
        writer_->write(frame);
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      if (error) {
        error_ = error;
        ++stats_.dropped;
      } else {
        ++stats_.written;
      }
    }
  }

  std::string path_;
  std::unique_ptr<Writer> writer_;
  size_t capacity_;
  std::function<void(const std::string&)> warn_;
  mutable std::mutex mutex_;
  std::condition_variable queued_;
  std::deque<Frame> queue_;
  bool closing_ = false, closed_ = false;
  std::exception_ptr error_;
  RecorderStats stats_;
  std::thread thread_;  // last: starts after the members it uses
};

}  // namespace

std::unique_ptr<Recorder> openRecorder(const std::string& path, const CameraModel& camera,
                                       const RecorderOptions& options) {
  const std::string ext = std::filesystem::path(path).extension().string();
  VKL_CHECK(options.queue_frames > 0) << path << ": the recorder's queue must hold at least one frame";
  if (ext == ".oni") {
    auto* device = dynamic_cast<Openni2Stream*>(options.source);
    VKL_CHECK(device) << path << ": a .oni recording needs an OpenNI2 device as the source "
                      << "(record a log or replay to .klg or a folder instead)";
    return device->recordOni(path);
  }
  if (ext == ".klg")
    return std::make_unique<QueuedRecorder<io::KlgWriter>>(
        path, std::make_unique<io::KlgWriter>(path, camera, options.klg), options);
  return std::make_unique<QueuedRecorder<io::FolderWriter>>(
      path, std::make_unique<io::FolderWriter>(path, camera), options);
}

}  // namespace vklabel::capture
