#include "core/fusion/scan_stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vklabel::fusion {

void ScanStats::add(const StreamProgress& p) {
  const FrameResult& r = p.result;
  latencies_ms_.push_back(p.latency_ms);
  done_.push_back(Clock::now());
  status_ = r.status;
  last_frame_ = r.index;
  surfels_ = r.surfels;
  skipped_ = p.skipped;
  stream_ = p.stats;
  lost_frames_ += r.status == TrackingStatus::Lost;
  if (r.loop.kind != LoopKind::None) {
    ++loops_;
    char text[160];
    std::snprintf(text, sizeof(text), "%s loop at frame %d: %.1f mm / %.2f deg%s", loopKindName(r.loop.kind), r.index,
                  1e3 * r.loop.correction_m, r.loop.correction_deg, r.loop.deformed ? ", map deformed" : "");
    last_loop_ = text;
  }
}

double ScanStats::fps() const {
  if (done_.size() < 2) return 0.0;
  const auto last = done_.back();
  // The frames within the last second, counted from the first of them.
  auto first = std::lower_bound(done_.begin(), done_.end(), last - std::chrono::seconds(1));
  if (first == done_.end() - 1) first = done_.end() - 2;
  const double s = std::chrono::duration<double>(last - *first).count();
  return s > 0 ? double(done_.end() - 1 - first) / s : 0.0;
}

double ScanStats::latencyPercentileMs(double p) const {
  if (latencies_ms_.empty()) return 0.0;
  std::vector<double> sorted = latencies_ms_;
  std::sort(sorted.begin(), sorted.end());
  // Nearest rank: the smallest latency at least p % of the frames do not exceed.
  const size_t rank = size_t(std::ceil(p / 100.0 * double(sorted.size())));
  return sorted[std::clamp<size_t>(rank, 1, sorted.size()) - 1];
}

double ScanStats::wallSeconds() const {
  return std::chrono::duration<double>((done_.empty() ? Clock::now() : done_.back()) - start_).count();
}

std::string ScanStats::statusLine() const {
  char line[256];
  std::snprintf(line, sizeof(line),
                "frame=%d fps=%.1f latency_ms=%.1f state=%s surfels=%u skipped=%zu dropped=%llu loops=%d lost=%d",
                last_frame_, fps(), lastLatencyMs(), statusName(status_), surfels_, skipped_,
                (unsigned long long)stream_.lost, loops_, lost_frames_);
  return line;
}

std::string ScanStats::json(double view_fps) const {
  const double wall = wallSeconds();
  char text[768];
  std::snprintf(text, sizeof(text),
                "{\n  \"received\": %llu,\n  \"fused\": %zu,\n  \"skipped\": %zu,\n  \"dropped\": %llu,\n"
                "  \"tracking_lost\": %d,\n  \"loops\": %d,\n  \"latency_ms_p50\": %.3f,\n  \"latency_ms_p99\": %.3f,\n"
                "  \"latency_ms_max\": %.3f,\n  \"fusion_fps\": %.2f,\n  \"wall_s\": %.3f",
                (unsigned long long)stream_.received, fused(), skipped_, (unsigned long long)stream_.lost,
                lost_frames_, loops_, latencyPercentileMs(50), latencyPercentileMs(99), latencyPercentileMs(100),
                wall > 0 ? double(fused()) / wall : 0.0, wall);
  std::string out = text;
  if (view_fps >= 0) {
    std::snprintf(text, sizeof(text), ",\n  \"view_fps\": %.2f", view_fps);
    out += text;
  }
  return out + "\n}\n";
}

}  // namespace vklabel::fusion
