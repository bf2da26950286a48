#pragma once
// The Vulkan context: instance, one physical device, one compute(+graphics) queue, a command
// pool, and optional validation. One object owns them all; no globals. Move-only.
#include <vulkan/vulkan.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace vklabel::gpu {

class Profiler;

struct DeviceInfo {
  uint32_t index = 0;
  std::string name;
  VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
  uint32_t api_version = 0;
  std::string driver;
  uint64_t device_local_bytes = 0;
  float timestamp_period_ns = 1.0f;  // nanoseconds per timestamp tick
  bool timestamps = false;           // compute queue supports timestamp queries
  bool int64 = false;                // shaderInt64 (enabled when present)
  bool int64_atomics = false;        // shaderInt64 and shaderBufferInt64Atomics (enabled when present)
};

const char* deviceTypeName(VkPhysicalDeviceType t);
// Every Vulkan device the loader sees (creates a short-lived instance).
std::vector<DeviceInfo> listDevices();

struct ContextOptions {
  // Device by index ("0") or case-insensitive name substring ("llvmpipe", "H100"); empty means
  // $VKLABEL_DEVICE, else the first discrete GPU, else the first integrated, else any (lavapipe).
  std::string device;
  // Enables VK_LAYER_KHRONOS_validation; every message is recorded (see validationMessages()).
  bool validation = false;
  // Extra extensions to enable, e.g. a window's surface extensions (glfwGetRequiredInstanceExtensions)
  // and VK_KHR_swapchain; construction fails naming any the instance or device lacks.
  std::vector<std::string> instance_extensions;
  std::vector<std::string> device_extensions;
};

class Context {
 public:
  explicit Context(const ContextOptions& options = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physicalDevice() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  uint32_t queueFamily() const { return queue_family_; }
  const DeviceInfo& info() const { return info_; }
  const VkPhysicalDeviceLimits& limits() const { return limits_; }

  // Memory type with all `required` flags; prefers one that also has `preferred`.
  uint32_t findMemoryType(uint32_t type_bits, VkMemoryPropertyFlags required,
                          VkMemoryPropertyFlags preferred = 0) const;
  VkMemoryPropertyFlags memoryTypeFlags(uint32_t type) const;

  // Records commands into the context's one primary command buffer (reused: nothing is
  // allocated per submission), submits it signalling the next value of a timeline semaphore and
  // waits for that value. With a Profiler attached, the GPU time of the submission is added to
  // `label` (split by markStage).
  void submitAndWait(const std::function<void(VkCommandBuffer)>& record, const char* label = nullptr) const;
  // Inside a labelled submitAndWait being profiled: the GPU time from this point on counts
  // toward `label` (one submission holding several stages keeps their times apart). A no-op
  // otherwise; at most Profiler::kStageMarks stages a submission.
  void markStage(VkCommandBuffer cmd, const char* label) const;
  // Submits a recorded command buffer that signals `fence` on completion and returns at once
  // (see InFlightCommands). Shares submitAndWait's queue lock.
  void submit(VkCommandBuffer cmd, VkFence fence) const;

  // Queue submissions and CPU waits for the GPU so far (submitAndWait, submit and
  // InFlightCommands alike), for benchmarks: round trips per frame.
  struct SubmitCounts {
    uint64_t submits = 0, waits = 0;
  };
  SubmitCounts submitCounts() const { return {submits_.load(), waits_.load()}; }

  // The profiler attached to this context (gpu::Profiler attaches itself), or null.
  Profiler* profiler() const { return profiler_; }

  // Validation messages recorded so far (warnings and errors), if validation is on.
  std::vector<std::string> validationMessages() const;
  bool validationEnabled() const { return messenger_ != VK_NULL_HANDLE; }

  PFN_vkCmdPushDescriptorSetKHR cmdPushDescriptorSet = nullptr;

 private:
  void release();  // destroys the Vulkan handles (also on a failed construction)
  static VKAPI_ATTR VkBool32 VKAPI_CALL onValidation(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                                     VkDebugUtilsMessageTypeFlagsEXT,
                                                     const VkDebugUtilsMessengerCallbackDataEXT*,
                                                     void*);
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queue_family_ = 0;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;    // submitAndWait's, reset before each recording
  VkSemaphore timeline_ = VK_NULL_HANDLE;   // signalled with ++timeline_value_ by each submitAndWait
  mutable uint64_t timeline_value_ = 0;     // under submit_mutex_
  mutable std::atomic<uint64_t> submits_{0}, waits_{0};
  DeviceInfo info_;
  VkPhysicalDeviceLimits limits_{};
  VkPhysicalDeviceMemoryProperties memory_{};
  mutable std::mutex log_mutex_;
  std::vector<std::string> validation_log_;
  mutable std::mutex submit_mutex_;
  friend class Profiler;
  friend class InFlightCommands;  // counts its waits
  Profiler* profiler_ = nullptr;
};

// One reusable command buffer with its own pool and fence, for work kept in flight while the
// CPU does something else: submit() returns once the work is queued, wait() blocks until it has
// completed. Several of these queue batches back to back on the context's one queue, which
// runs them in submission order (a barrier at the start of a command buffer also orders it
// after the earlier submissions). Not thread-safe by itself; move-only.
class InFlightCommands {
 public:
  explicit InFlightCommands(const Context& ctx);
  ~InFlightCommands();  // waits for the last submission
  InFlightCommands(InFlightCommands&& o) noexcept { *this = std::move(o); }
  InFlightCommands& operator=(InFlightCommands&& o) noexcept;
  InFlightCommands(const InFlightCommands&) = delete;
  InFlightCommands& operator=(const InFlightCommands&) = delete;

  // Waits for the previous submission, records with `record` and submits.
  void submit(const std::function<void(VkCommandBuffer)>& record);
  void wait() const;  // no-op when nothing was submitted since the last wait
  bool pending() const { return pending_; }

 private:
  void release();
  const Context* ctx_ = nullptr;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  mutable bool pending_ = false;
};

// The device chosen for `options` among `devices` (throws vklabel::Error listing the
// candidates when nothing matches). Separate from Context so it is testable without a GPU.
uint32_t chooseDevice(const std::vector<DeviceInfo>& devices, const std::string& request);

}  // namespace vklabel::gpu
