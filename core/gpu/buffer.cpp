#include "core/gpu/buffer.h"

#include <algorithm>
#include <utility>

#include "core/gpu/check.h"

namespace vklabel::gpu {

RawBuffer::RawBuffer(const Context& ctx, VkDeviceSize bytes, VkBufferUsageFlags extra_usage, bool host)
    : ctx_(&ctx), bytes_(bytes) {
  VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bi.size = bytes;
  bi.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
             VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | extra_usage;
  bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VKL_VK(vkCreateBuffer(ctx.device(), &bi, nullptr, &buffer_));
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(ctx.device(), buffer_, &req);
  uint32_t type = host ? ctx.findMemoryType(req.memoryTypeBits,
                                            VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT,
                                            VK_MEMORY_PROPERTY_HOST_COHERENT_BIT | VK_MEMORY_PROPERTY_HOST_CACHED_BIT)
                       : ctx.findMemoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = type;
  VkResult r = vkAllocateMemory(ctx.device(), &ai, nullptr, &memory_);
  if (r != VK_SUCCESS) {
    release();
    VKL_FAIL() << "cannot allocate " << bytes << " bytes of GPU memory on '" << ctx.info().name
               << "' (" << resultName(r) << ")";
  }
  VKL_VK(vkBindBufferMemory(ctx.device(), buffer_, memory_, 0));
  VkMemoryPropertyFlags flags = ctx.memoryTypeFlags(type);
  if (flags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) {
    VKL_VK(vkMapMemory(ctx.device(), memory_, 0, VK_WHOLE_SIZE, 0, &mapped_));
    coherent_ = (flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) != 0;
  }
}

RawBuffer::~RawBuffer() { release(); }

RawBuffer& RawBuffer::staging(VkDeviceSize bytes) const {
  // Grown by half again at least: a growing map read back every few frames (the scan window's)
  // would otherwise allocate and map new host memory each time.
  if (!staging_ || staging_->bytes() < bytes)
    staging_ = std::make_unique<RawBuffer>(*ctx_, staging_ ? std::max(bytes, staging_->bytes() * 3 / 2) : bytes, 0, true);
  return *staging_;
}

void RawBuffer::release() {
  staging_.reset();
  if (!ctx_) return;
  for (const auto& [format, view] : texel_views_) vkDestroyBufferView(ctx_->device(), view, nullptr);
  texel_views_.clear();
  if (buffer_) vkDestroyBuffer(ctx_->device(), buffer_, nullptr);
  if (memory_) vkFreeMemory(ctx_->device(), memory_, nullptr);
  buffer_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
  mapped_ = nullptr;
}

RawBuffer& RawBuffer::operator=(RawBuffer&& o) noexcept {
  if (this != &o) {
    release();
    ctx_ = std::exchange(o.ctx_, nullptr);
    buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
    memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
    bytes_ = std::exchange(o.bytes_, 0);
    mapped_ = std::exchange(o.mapped_, nullptr);
    coherent_ = o.coherent_;
    staging_ = std::move(o.staging_);
    texel_views_ = std::exchange(o.texel_views_, {});
  }
  return *this;
}

void RawBuffer::uploadBytes(const void* src, VkDeviceSize bytes, VkDeviceSize offset) {
  if (bytes == 0) return;
  VKL_CHECK(offset + bytes <= bytes_) << "upload overruns a GPU buffer of " << bytes_ << " bytes";
  if (mapped_) {
    std::memcpy(static_cast<char*>(mapped_) + offset, src, bytes);
    if (!coherent_) {
      VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE, nullptr, memory_, 0, VK_WHOLE_SIZE};
      VKL_VK(vkFlushMappedMemoryRanges(ctx_->device(), 1, &range));
    }
    return;
  }
  RawBuffer& stage = staging(bytes);
  stage.uploadBytes(src, bytes);
  ctx_->submitAndWait([&](VkCommandBuffer cmd) {
    VkBufferCopy region{0, offset, bytes};
    vkCmdCopyBuffer(cmd, stage.handle(), buffer_, 1, &region);
  });
}

void RawBuffer::downloadBytes(void* dst, VkDeviceSize bytes, VkDeviceSize offset) const {
  if (bytes == 0) return;
  VKL_CHECK(offset + bytes <= bytes_) << "readback overruns a GPU buffer of " << bytes_ << " bytes";
  if (mapped_) {
    if (!coherent_) {
      VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE, nullptr, memory_, 0, VK_WHOLE_SIZE};
      VKL_VK(vkInvalidateMappedMemoryRanges(ctx_->device(), 1, &range));
    }
    std::memcpy(dst, static_cast<const char*>(mapped_) + offset, bytes);
    return;
  }
  RawBuffer& stage = staging(bytes);
  ctx_->submitAndWait([&](VkCommandBuffer cmd) {
    VkBufferCopy region{offset, 0, bytes};
    vkCmdCopyBuffer(cmd, buffer_, stage.handle(), 1, &region);
  });
  stage.downloadBytes(dst, bytes);
}

const void* RawBuffer::hostData() const {
  VKL_CHECK(mapped_) << "hostData() of a GPU buffer that is not host-visible";
  if (!coherent_) {
    VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE, nullptr, memory_, 0, VK_WHOLE_SIZE};
    VKL_VK(vkInvalidateMappedMemoryRanges(ctx_->device(), 1, &range));
  }
  return mapped_;
}

void RawBuffer::recordFill(VkCommandBuffer cmd, uint32_t value, VkDeviceSize bytes) const {
  if (bytes != 0) vkCmdFillBuffer(cmd, buffer_, 0, bytes, value);
}

VkBufferView RawBuffer::texelView(VkFormat format, uint32_t texel_bytes) const {
  for (const auto& [f, view] : texel_views_)
    if (f == format) return view;
  VKL_CHECK(bytes_ / texel_bytes <= ctx_->limits().maxTexelBufferElements)
      << "a GPU buffer of " << bytes_ << " bytes is " << bytes_ / texel_bytes << " texels; device '" << ctx_->info().name
      << "' reads at most " << ctx_->limits().maxTexelBufferElements << " through a texel view";
  VkBufferViewCreateInfo vi{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
  vi.buffer = buffer_;
  vi.format = format;
  vi.offset = 0;
  vi.range = VK_WHOLE_SIZE;
  VkBufferView view = VK_NULL_HANDLE;
  VKL_VK(vkCreateBufferView(ctx_->device(), &vi, nullptr, &view));
  texel_views_.emplace_back(format, view);
  return view;
}

void computeBarrier(VkCommandBuffer cmd) {
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                     VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_HOST_READ_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                       VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT |
                           VK_PIPELINE_STAGE_HOST_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
                       0, 1, &mb, 0, nullptr, 0, nullptr);
}

}  // namespace vklabel::gpu
