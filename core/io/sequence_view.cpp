#include "core/io/sequence_view.h"

#include <charconv>
#include <cmath>
#include <sstream>

#include "core/types/error.h"

namespace vklabel::io {

namespace {

class SequenceView final : public FrameSource {
 public:
  SequenceView(std::unique_ptr<FrameSource> base, std::vector<size_t> frames, double fps)
      : base_(std::move(base)), frames_(std::move(frames)), fps_(fps) {
    VKL_CHECK(fps_ > 0.0) << base_->path() << ": a frame sequence needs a positive frame rate, got " << fps_;
    VKL_CHECK(!frames_.empty()) << base_->path() << ": the frame sequence is empty";
    for (size_t f : frames_)
      VKL_CHECK(f < base_->size()) << base_->path() << ": the frame sequence names frame " << f << " but the log has "
                                   << base_->size() << " frames (0-" << base_->size() - 1 << ")";
    const std::optional<Trajectory> gt = base_->groundTruth();
    if (!gt || gt->empty()) return;
    // Base frame -> its ground-truth pose: the nearest stamp within half a frame period.
    const double window = 0.5 / (base_->camera().fps > 0 ? base_->camera().fps : fps_);
    Trajectory view;
    for (size_t k = 0; k < frames_.size(); ++k) {
      const double t = base_->timestamp(frames_[k]);
      const StampedPose* best = nullptr;
      for (const StampedPose& p : gt->poses)
        if (std::abs(p.timestamp - t) <= window && (!best || std::abs(p.timestamp - t) < std::abs(best->timestamp - t)))
          best = &p;
      if (best) view.poses.push_back({timestamp(k), best->T_world_camera});
    }
    if (!view.empty()) truth_ = std::move(view);
  }

  LogFormat format() const override { return base_->format(); }
  const std::string& path() const override { return base_->path(); }
  size_t size() const override { return frames_.size(); }
  Frame read(size_t index) override {
    VKL_CHECK(index < frames_.size()) << path() << ": frame " << index << " of a " << frames_.size()
                                      << "-frame sequence";
    Frame f = base_->read(frames_[index]);
    f.index = int(index);
    f.timestamp = timestamp(index);
    return f;
  }
  double timestamp(size_t index) const override { return double(index) / fps_; }
  const CameraModel& camera() const override { return base_->camera(); }
  std::optional<Trajectory> groundTruth() const override { return truth_; }
  std::string cameraOrigin() const override { return base_->cameraOrigin(); }
  std::string cameraWarning() const override { return base_->cameraWarning(); }

 private:
  std::unique_ptr<FrameSource> base_;
  std::vector<size_t> frames_;
  double fps_;
  std::optional<Trajectory> truth_;
};

}  // namespace

std::unique_ptr<FrameSource> sequenceView(std::unique_ptr<FrameSource> base, std::vector<size_t> frames, double fps) {
  VKL_CHECK(base) << "sequenceView: no log";
  return std::make_unique<SequenceView>(std::move(base), std::move(frames), fps);
}

std::vector<size_t> parseFrameList(const std::string& text) {
  std::vector<size_t> out;
  std::stringstream items(text);
  std::string item;
  auto number = [&](const std::string& s, size_t& v) {
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return ec == std::errc() && end == s.data() + s.size() && !s.empty();
  };
  while (std::getline(items, item, ',')) {
    const size_t dash = item.find('-');
    size_t a = 0, b = 0;
    const bool ok = dash == std::string::npos ? number(item, a) && (b = a, true)
                                              : number(item.substr(0, dash), a) && number(item.substr(dash + 1), b);
    VKL_CHECK(ok) << "frame list '" << text << "': '" << item
                  << "' is not a frame or a range (expected e.g. 0-499,499-0 or 0-300,40)";
    for (size_t f = a;; f = a <= b ? f + 1 : f - 1) {
      out.push_back(f);
      if (f == b) break;
    }
  }
  VKL_CHECK(!out.empty()) << "frame list '" << text << "' names no frames (expected e.g. 0-499,499-0)";
  return out;
}

}  // namespace vklabel::io
