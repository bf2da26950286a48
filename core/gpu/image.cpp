#include "core/gpu/image.h"

#include <algorithm>
#include <utility>

#include "core/gpu/buffer.h"
#include "core/gpu/check.h"

namespace vklabel::gpu {

namespace {
size_t bytesOf(VkFormat f) {
  switch (f) {
    case VK_FORMAT_R8_UINT:
    case VK_FORMAT_R8_UNORM: return 1;
    case VK_FORMAT_R16_UINT:
    case VK_FORMAT_R16_UNORM: return 2;
    case VK_FORMAT_R32_UINT:
    case VK_FORMAT_R32_SFLOAT:
    case VK_FORMAT_R8G8B8A8_UNORM:
    case VK_FORMAT_R8G8B8A8_UINT:
    case VK_FORMAT_D32_SFLOAT: return 4;
    case VK_FORMAT_R32G32_SFLOAT: return 8;
    case VK_FORMAT_R32G32B32A32_SFLOAT: return 16;
    default: VKL_FAIL() << "Image2D: unsupported format " << int(f);
  }
}

bool isDepth(VkFormat f) { return f == VK_FORMAT_D32_SFLOAT; }

}  // namespace

void recordLayoutTransition(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                            VkImageAspectFlags aspect) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = from == VK_IMAGE_LAYOUT_UNDEFINED ? 0 : VK_ACCESS_MEMORY_WRITE_BIT;
  b.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {aspect, 0, 1, 0, 1};
  const VkPipelineStageFlags src =
      from == VK_IMAGE_LAYOUT_UNDEFINED ? VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT : VK_PIPELINE_STAGE_ALL_COMMANDS_BIT;
  vkCmdPipelineBarrier(cmd, src, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0, nullptr, 0, nullptr, 1, &b);
}

size_t Image2D::texelBytes() const { return bytesOf(format_); }

Image2D::Image2D(const Context& ctx, uint32_t width, uint32_t height, VkFormat format, VkImageUsageFlags extra_usage)
    : ctx_(&ctx), format_(format), width_(width), height_(height) {
  bytesOf(format);  // rejects unsupported formats early
  const VkImageAspectFlags aspect = isDepth(format) ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT;
  VkImageCreateInfo ci{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ci.imageType = VK_IMAGE_TYPE_2D;
  ci.format = format;
  ci.extent = {width, height, 1};
  ci.mipLevels = 1;
  ci.arrayLayers = 1;
  ci.samples = VK_SAMPLE_COUNT_1_BIT;
  ci.tiling = VK_IMAGE_TILING_OPTIMAL;
  VkFormatProperties fp;
  vkGetPhysicalDeviceFormatProperties(ctx.physicalDevice(), format, &fp);
  // Storage use only where the format allows it (e.g. 16-bit UINT storage is optional).
  const bool storage = fp.optimalTilingFeatures & VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT;
  ci.usage = VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | extra_usage |
             (storage ? VK_IMAGE_USAGE_STORAGE_BIT : 0);
  ci.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VKL_VK(vkCreateImage(ctx.device(), &ci, nullptr, &image_));
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(ctx.device(), image_, &req);
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = ctx.findMemoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  VkResult r = vkAllocateMemory(ctx.device(), &ai, nullptr, &memory_);
  if (r != VK_SUCCESS) {
    release();
    VKL_FAIL() << "cannot allocate a " << width << "x" << height << " image on '" << ctx.info().name << "' ("
               << resultName(r) << ")";
  }
  VKL_VK(vkBindImageMemory(ctx.device(), image_, memory_, 0));
  VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vi.image = image_;
  vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vi.format = format;
  vi.subresourceRange = {aspect, 0, 1, 0, 1};
  VKL_VK(vkCreateImageView(ctx.device(), &vi, nullptr, &view_));
  ctx.submitAndWait([&](VkCommandBuffer cmd) {
    recordLayoutTransition(cmd, image_, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL, aspect);
  });
}

Image2D::~Image2D() { release(); }

void Image2D::release() {
  if (!ctx_) return;
  if (view_) vkDestroyImageView(ctx_->device(), view_, nullptr);
  if (image_) vkDestroyImage(ctx_->device(), image_, nullptr);
  if (memory_) vkFreeMemory(ctx_->device(), memory_, nullptr);
  view_ = VK_NULL_HANDLE;
  image_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
}

Image2D& Image2D::operator=(Image2D&& o) noexcept {
  if (this != &o) {
    release();
    ctx_ = std::exchange(o.ctx_, nullptr);
    image_ = std::exchange(o.image_, VK_NULL_HANDLE);
    view_ = std::exchange(o.view_, VK_NULL_HANDLE);
    memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
    format_ = o.format_;
    width_ = o.width_;
    height_ = o.height_;
  }
  return *this;
}

void Image2D::upload(const void* texels, size_t bytes) {
  const size_t expect = size_t(width_) * height_ * texelBytes();
  VKL_CHECK(bytes == expect) << "image upload of " << bytes << " bytes, expected " << expect;
  RawBuffer staging(*ctx_, bytes, 0, true);
  staging.uploadBytes(texels, bytes);
  const VkImageAspectFlags aspect = isDepth(format_) ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT;
  ctx_->submitAndWait([&](VkCommandBuffer cmd) {
    VkBufferImageCopy region{};
    region.imageSubresource = {aspect, 0, 0, 1};
    region.imageExtent = {width_, height_, 1};
    recordLayoutTransition(cmd, image_, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, aspect);
    vkCmdCopyBufferToImage(cmd, staging.handle(), image_, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    recordLayoutTransition(cmd, image_, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_GENERAL, aspect);
  });
}

std::vector<uint8_t> Image2D::download() const {
  const size_t bytes = size_t(width_) * height_ * texelBytes();
  RawBuffer staging(*ctx_, bytes, 0, true);
  ctx_->submitAndWait([&](VkCommandBuffer cmd) { recordCopyTo(cmd, staging.handle(), 0); });
  std::vector<uint8_t> out(bytes);
  staging.downloadBytes(out.data(), bytes);
  return out;
}

void Image2D::recordCopyTo(VkCommandBuffer cmd, VkBuffer buffer, VkDeviceSize offset, uint32_t rows) const {
  const VkImageAspectFlags aspect = isDepth(format_) ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT;
  VkBufferImageCopy region{};
  region.bufferOffset = offset;
  region.imageSubresource = {aspect, 0, 0, 1};
  region.imageExtent = {width_, rows ? std::min(rows, height_) : height_, 1};
  recordLayoutTransition(cmd, image_, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, aspect);
  vkCmdCopyImageToBuffer(cmd, image_, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buffer, 1, &region);
  recordLayoutTransition(cmd, image_, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_GENERAL, aspect);
}

}  // namespace vklabel::gpu
