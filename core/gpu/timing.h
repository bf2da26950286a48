#pragma once
// GPU time from timestamp queries, kept out of the Context (Filament's VulkanQueryManager,
// Kompute's Sequence::getTimestamps). GpuTimer is a pool of timestamps a caller writes into its
// own command buffers; Profiler, attached to a Context, times its labelled submissions and,
// optionally, each compute dispatch inside them.
#include <vulkan/vulkan.h>

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace vklabel::gpu {

class Context;

// mark() records a timestamp once all prior work has reached `stage`; elapsedMs(a, b) reads two.
class GpuTimer {
 public:
  GpuTimer(const Context& ctx, uint32_t max_marks);
  ~GpuTimer();
  GpuTimer(const GpuTimer&) = delete;
  GpuTimer& operator=(const GpuTimer&) = delete;
  bool supported() const { return pool_ != VK_NULL_HANDLE; }  // false: the device has no timestamps
  uint32_t capacity() const { return max_; }
  void reset(VkCommandBuffer cmd);
  void mark(VkCommandBuffer cmd, uint32_t index,
            VkPipelineStageFlagBits stage = VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
  // Reads marks 0..count-1 after the submission completed; milliseconds between a and b.
  std::vector<uint64_t> read(uint32_t count) const;
  double elapsedMs(const std::vector<uint64_t>& ticks, uint32_t a, uint32_t b) const;

 private:
  const Context& ctx_;
  VkQueryPool pool_ = VK_NULL_HANDLE;
  uint32_t max_ = 0;
};

struct KernelTime {
  double ms = 0.0;
  uint64_t dispatches = 0;
};

// While it lives, every labelled Context::submitAndWait is timed (first to last command) and
// its milliseconds summed by label; Context::markStage splits a submission into stages with
// labels of their own. With kernel timing on as well, each compute dispatch
// recorded inside such a submission is timed on its own and summed by kernel (shader name with
// its variant). Unlabelled submissions and InFlightCommands are never timed. One profiler per
// context at a time; results are safe to read from any thread.
class Profiler {
 public:
  explicit Profiler(Context& ctx);  // attaches itself to `ctx`
  ~Profiler();                      // detaches
  Profiler(const Profiler&) = delete;
  Profiler& operator=(const Profiler&) = delete;

  bool supported() const { return submissions_.supported(); }
  // Stages a submission can be split into (Context::markStage); later marks are ignored.
  static constexpr uint32_t kStageMarks = 16;

  std::map<std::string, double> submissionMs() const;  // by label, since resetSubmissions()
  void resetSubmissions();

  void setKernelTiming(bool on);
  std::map<std::string, KernelTime> kernelTimes() const;  // by kernel, since resetKernelTimes()
  void resetKernelTimes();

 private:
  friend class Context;          // brackets each labelled submission
  friend class ComputePipeline;  // brackets each dispatch

  void beginSubmission(VkCommandBuffer cmd, const char* label);
  void markStage(VkCommandBuffer cmd, const char* label);  // no-op unless `cmd` is being timed
  void endSubmission(VkCommandBuffer cmd);
  void cancelSubmission();  // recording failed: nothing to collect
  void collect();           // once the submission has completed
  // No-ops unless `cmd` is the submission being timed with kernel timing on.
  void beginDispatch(VkCommandBuffer cmd, const std::string& kernel);
  void endDispatch(VkCommandBuffer cmd);
  // A copy of, or clearing, one of the results under results_mutex_.
  template <typename Results>
  Results snapshot(const Results& results) const;
  template <typename Results>
  void clear(Results& results);

  // Timestamps per submission for kernel timing, two per dispatch; the dispatches past it go
  // untimed (they still count in their submission's time).
  static constexpr uint32_t kKernelMarks = 4096;

  Context& ctx_;
  GpuTimer submissions_;                   // start, stage marks and end of the submission being timed
  VkCommandBuffer timed_ = VK_NULL_HANDLE; // the submission being recorded and timed
  std::vector<std::string> stages_;        // its stages' labels: stage k runs from mark k to k + 1
  std::optional<GpuTimer> kernel_timer_;  // engaged: kernel timing on
  // The submission being recorded, timed per dispatch; read by dispatches recorded on any thread.
  std::atomic<VkCommandBuffer> recording_{VK_NULL_HANDLE};
  std::vector<std::string> marks_;  // its dispatches so far
  bool dispatch_open_ = false;      // the last dispatch's start was timed
  mutable std::mutex results_mutex_;
  std::map<std::string, double> submission_ms_;
  std::map<std::string, KernelTime> kernel_times_;
};

}  // namespace vklabel::gpu
