#pragma once
// 2-D storage images with one owner and explicit upload/readback (through a staging buffer).
// Kept in VK_IMAGE_LAYOUT_GENERAL between uses; copies transition to the transfer layouts and back.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <vector>

#include "core/gpu/context.h"

namespace vklabel::gpu {

// Records a layout transition of `image` (one mip level, one layer) with a full memory
// dependency: copies and layout changes are rare, so simplicity wins over tight stage masks.
// From a defined layout it waits for every earlier command (a copy, a render pass).
void recordLayoutTransition(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                            VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT);

class Image2D {
 public:
  Image2D() = default;
  Image2D(const Context& ctx, uint32_t width, uint32_t height, VkFormat format,
          VkImageUsageFlags extra_usage = 0);
  ~Image2D();
  Image2D(Image2D&& o) noexcept { *this = std::move(o); }
  Image2D& operator=(Image2D&& o) noexcept;
  Image2D(const Image2D&) = delete;
  Image2D& operator=(const Image2D&) = delete;

  VkImage handle() const { return image_; }
  VkImageView view() const { return view_; }
  VkFormat format() const { return format_; }
  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  size_t texelBytes() const;

  // Tightly packed rows, width * height * texelBytes() bytes.
  void upload(const void* texels, size_t bytes);
  std::vector<uint8_t> download() const;
  // Records a copy of the tightly packed texels of the first `rows` rows (0: all) into `buffer` at
  // byte `offset` (transfer layout and back to GENERAL); the caller places barriers around it.
  void recordCopyTo(VkCommandBuffer cmd, VkBuffer buffer, VkDeviceSize offset, uint32_t rows = 0) const;

 private:
  const Context* ctx_ = nullptr;
  VkImage image_ = VK_NULL_HANDLE;
  VkImageView view_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  uint32_t width_ = 0, height_ = 0;
  void release();
};

}  // namespace vklabel::gpu
