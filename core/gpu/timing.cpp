#include "core/gpu/timing.h"

#include "core/gpu/check.h"
#include "core/gpu/context.h"

namespace vklabel::gpu {

GpuTimer::GpuTimer(const Context& ctx, uint32_t max_marks) : ctx_(ctx), max_(max_marks) {
  if (!ctx.info().timestamps) return;
  VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
  qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
  qi.queryCount = max_marks;
  VKL_VK(vkCreateQueryPool(ctx.device(), &qi, nullptr, &pool_));
}

GpuTimer::~GpuTimer() {
  if (pool_) vkDestroyQueryPool(ctx_.device(), pool_, nullptr);
}

void GpuTimer::reset(VkCommandBuffer cmd) {
  if (pool_) vkCmdResetQueryPool(cmd, pool_, 0, max_);
}

void GpuTimer::mark(VkCommandBuffer cmd, uint32_t index, VkPipelineStageFlagBits stage) {
  VKL_CHECK(index < max_) << "timestamp index " << index << " >= " << max_;
  if (pool_) vkCmdWriteTimestamp(cmd, stage, pool_, index);
}

std::vector<uint64_t> GpuTimer::read(uint32_t count) const {
  std::vector<uint64_t> ticks(count, 0);
  if (pool_ && count)
    VKL_VK(vkGetQueryPoolResults(ctx_.device(), pool_, 0, count, count * sizeof(uint64_t), ticks.data(),
                                 sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  return ticks;
}

double GpuTimer::elapsedMs(const std::vector<uint64_t>& ticks, uint32_t a, uint32_t b) const {
  return double(ticks[b] - ticks[a]) * ctx_.info().timestamp_period_ns * 1e-6;
}

Profiler::Profiler(Context& ctx) : ctx_(ctx), submissions_(ctx, kStageMarks + 1) {
  VKL_CHECK(!ctx.profiler_) << "a profiler is already attached to this context";
  ctx.profiler_ = this;
}

Profiler::~Profiler() { ctx_.profiler_ = nullptr; }

template <typename Results>
Results Profiler::snapshot(const Results& results) const {
  std::lock_guard<std::mutex> lock(results_mutex_);
  return results;
}

template <typename Results>
void Profiler::clear(Results& results) {
  std::lock_guard<std::mutex> lock(results_mutex_);
  results.clear();
}

std::map<std::string, double> Profiler::submissionMs() const { return snapshot(submission_ms_); }

void Profiler::resetSubmissions() { clear(submission_ms_); }

void Profiler::setKernelTiming(bool on) {
  if (on && !kernel_timer_)
    kernel_timer_.emplace(ctx_, kKernelMarks);
  else if (!on)
    kernel_timer_.reset();
}

std::map<std::string, KernelTime> Profiler::kernelTimes() const { return snapshot(kernel_times_); }

void Profiler::resetKernelTimes() { clear(kernel_times_); }

void Profiler::beginSubmission(VkCommandBuffer cmd, const char* label) {
  submissions_.reset(cmd);
  if (kernel_timer_ && kernel_timer_->supported()) {
    kernel_timer_->reset(cmd);
    marks_.clear();
    dispatch_open_ = false;
    recording_ = cmd;
  }
  timed_ = cmd;
  stages_.assign(1, label);
  submissions_.mark(cmd, 0, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT);
}

void Profiler::markStage(VkCommandBuffer cmd, const char* label) {
  if (cmd != timed_ || cmd == VK_NULL_HANDLE || stages_.size() >= kStageMarks) return;
  submissions_.mark(cmd, uint32_t(stages_.size()));
  stages_.emplace_back(label);
}

void Profiler::endSubmission(VkCommandBuffer cmd) {
  recording_ = VK_NULL_HANDLE;
  timed_ = VK_NULL_HANDLE;
  submissions_.mark(cmd, uint32_t(stages_.size()));
}

void Profiler::cancelSubmission() { recording_ = VK_NULL_HANDLE, timed_ = VK_NULL_HANDLE; }

void Profiler::collect() {
  const auto stages = uint32_t(stages_.size());
  const std::vector<uint64_t> ticks = submissions_.read(stages + 1);
  std::vector<uint64_t> marks;
  if (kernel_timer_ && !marks_.empty()) marks = kernel_timer_->read(uint32_t(2 * marks_.size()));
  std::lock_guard<std::mutex> lock(results_mutex_);
  for (uint32_t k = 0; k < stages; ++k) submission_ms_[stages_[k]] += submissions_.elapsedMs(ticks, k, k + 1);
  for (size_t k = 0; k < marks.size() / 2; ++k) {
    KernelTime& t = kernel_times_[marks_[k]];
    t.ms += kernel_timer_->elapsedMs(marks, uint32_t(2 * k), uint32_t(2 * k + 1));
    ++t.dispatches;
  }
}

void Profiler::beginDispatch(VkCommandBuffer cmd, const std::string& kernel) {
  if (cmd != recording_.load() || cmd == VK_NULL_HANDLE) return;
  dispatch_open_ = 2 * marks_.size() + 2 <= kKernelMarks;
  if (!dispatch_open_) return;
  marks_.push_back(kernel);
  kernel_timer_->mark(cmd, uint32_t(2 * marks_.size() - 2), VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT);
}

void Profiler::endDispatch(VkCommandBuffer cmd) {
  if (cmd != recording_.load() || cmd == VK_NULL_HANDLE) return;
  if (dispatch_open_) kernel_timer_->mark(cmd, uint32_t(2 * marks_.size() - 1));
  dispatch_open_ = false;
}

}  // namespace vklabel::gpu
