#pragma once
// Device buffers with one owner (move-only) and explicit upload/readback. Memory is device-local
// where the device has it; on host-visible memory (lavapipe, UMA) transfers are plain memcpy,
// otherwise they go through a staging buffer.
#include <vulkan/vulkan.h>

#include <cstddef>
#include <algorithm>
#include <cstring>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "core/gpu/context.h"
#include "core/types/error.h"

namespace vklabel::gpu {

class RawBuffer {
 public:
  RawBuffer() = default;
  // `host` = keep host-visible memory (staging/readback); otherwise device-local preferred.
  RawBuffer(const Context& ctx, VkDeviceSize bytes, VkBufferUsageFlags extra_usage = 0, bool host = false);
  ~RawBuffer();
  RawBuffer(RawBuffer&& o) noexcept { *this = std::move(o); }
  bool hostVisible() const { return mapped_ != nullptr; }
  RawBuffer& operator=(RawBuffer&& o) noexcept;
  RawBuffer(const RawBuffer&) = delete;
  RawBuffer& operator=(const RawBuffer&) = delete;

  VkBuffer handle() const { return buffer_; }
  VkDeviceSize bytes() const { return bytes_; }
  bool mapped() const { return mapped_ != nullptr; }

  void uploadBytes(const void* src, VkDeviceSize bytes, VkDeviceSize offset = 0);
  void downloadBytes(void* dst, VkDeviceSize bytes, VkDeviceSize offset = 0) const;
  // The memory of a host-visible buffer, to read in place (a readback without a copy) once the
  // GPU work writing it has completed; non-coherent memory is invalidated first.
  const void* hostData() const;
  // Records a fill with a 32-bit pattern (before a kernel that accumulates): the whole buffer,
  // or its first `bytes` (a multiple of 4; 0 records nothing).
  void recordFill(VkCommandBuffer cmd, uint32_t value, VkDeviceSize bytes = VK_WHOLE_SIZE) const;
  // A view of the whole buffer as a uniform texel buffer of `format`, made on first use and kept
  // with the buffer (for BindingKind::Texel*: lavapipe fetches texels with vector code, where a
  // storage-buffer load at a per-invocation index is a branchy loop over the SIMD lanes).
  // texel_bytes: the format's size, to check the device's texel count limit.
  VkBufferView texelView(VkFormat format, uint32_t texel_bytes) const;

 private:
  const Context* ctx_ = nullptr;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkDeviceSize bytes_ = 0;
  void* mapped_ = nullptr;
  bool coherent_ = true;
  // Reused for transfers to/from device-local memory: allocating a staging buffer per
  // transfer costs far more than the copy on discrete GPUs.
  mutable std::unique_ptr<RawBuffer> staging_;
  mutable std::vector<std::pair<VkFormat, VkBufferView>> texel_views_;
  RawBuffer& staging(VkDeviceSize bytes) const;
  void release();
};

// Where a typed buffer lives: device-local (default), or host-visible for small buffers the
// CPU reads every frame (reduction results, counters), so a readback is a memcpy.
enum class Memory { DeviceLocal, HostVisible };

// A typed storage buffer of `count` elements of T. T must match the GLSL std430 layout (see
// each module's layout.h for the shared structs).
template <typename T>
class Buffer {
 public:
  Buffer() = default;
  Buffer(const Context& ctx, size_t count, VkBufferUsageFlags extra_usage = 0, Memory memory = Memory::DeviceLocal)
      : raw_(ctx, VkDeviceSize(std::max<size_t>(count, 1) * sizeof(T)), extra_usage, memory == Memory::HostVisible),
        count_(count) {}

  size_t size() const { return count_; }
  VkBuffer handle() const { return raw_.handle(); }
  const RawBuffer& raw() const { return raw_; }
  RawBuffer& raw() { return raw_; }  // for byte-wise uploads

  void upload(std::span<const T> values, size_t first = 0) {
    VKL_CHECK(first + values.size() <= count_) << "upload of " << values.size() << " elements at " << first
                                               << " overruns a buffer of " << count_;
    raw_.uploadBytes(values.data(), values.size() * sizeof(T), first * sizeof(T));
  }
  std::vector<T> download(size_t count = size_t(-1), size_t first = 0) const {
    if (count == size_t(-1)) count = count_ - first;
    VKL_CHECK(first + count <= count_) << "readback of " << count << " elements overruns a buffer of " << count_;
    std::vector<T> out(count);
    raw_.downloadBytes(out.data(), count * sizeof(T), first * sizeof(T));
    return out;
  }
  // Host-visible buffers only (Memory::HostVisible): the elements in place, see RawBuffer::hostData.
  std::span<const T> hostView() const { return {static_cast<const T*>(raw_.hostData()), count_}; }
  // All elements, or the first `count`.
  void recordFill(VkCommandBuffer cmd, uint32_t value, size_t count = SIZE_MAX) const {
    raw_.recordFill(cmd, value, count >= count_ ? VK_WHOLE_SIZE : VkDeviceSize(count) * sizeof(T));
  }

 private:
  RawBuffer raw_;
  size_t count_ = 0;
};

// Execution + memory barrier between consecutive compute (and transfer) work in one command
// buffer, indirect dispatch arguments included. Global barriers are cheap on every driver we target and avoid per-buffer bookkeeping.
void computeBarrier(VkCommandBuffer cmd);

}  // namespace vklabel::gpu
