#include "gui/swapchain.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cstdint>

#include "core/gpu/check.h"
#include "core/types/error.h"

namespace vklabel::gui {

namespace {
constexpr VkImageLayout kSrc = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, kDst = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
}  // namespace

SwapchainPresenter::SwapchainPresenter(const gpu::Context& ctx, GLFWwindow* window) : ctx_(ctx) {
  VKL_VK(glfwCreateWindowSurface(ctx.instance(), window, nullptr, &surface_));
  try {
    VkBool32 supported = VK_FALSE;
    VKL_VK(vkGetPhysicalDeviceSurfaceSupportKHR(ctx.physicalDevice(), ctx.queueFamily(), surface_, &supported));
    VKL_CHECK(supported) << "'" << ctx.info().name
                         << "' cannot present to this window from its compute/graphics queue (try --present copy)";
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VKL_VK(vkCreateFence(ctx.device(), &fi, nullptr, &acquired_));
  } catch (...) {
    vkDestroySurfaceKHR(ctx.instance(), surface_, nullptr);
    throw;
  }
}

SwapchainPresenter::~SwapchainPresenter() {
  vkDeviceWaitIdle(ctx_.device());
  destroySwapchain();
  if (acquired_) vkDestroyFence(ctx_.device(), acquired_, nullptr);
  vkDestroySurfaceKHR(ctx_.instance(), surface_, nullptr);
}

VkExtent2D SwapchainPresenter::resize(int width, int height) {
  VkSurfaceCapabilitiesKHR caps;
  VKL_VK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(ctx_.physicalDevice(), surface_, &caps));
  VKL_CHECK(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT)
      << "the window's swapchain images cannot be blitted to on '" << ctx_.info().name << "' (try --present copy)";
  uint32_t n = 0;
  VKL_VK(vkGetPhysicalDeviceSurfaceFormatsKHR(ctx_.physicalDevice(), surface_, &n, nullptr));
  std::vector<VkSurfaceFormatKHR> formats(n);
  VKL_VK(vkGetPhysicalDeviceSurfaceFormatsKHR(ctx_.physicalDevice(), surface_, &n, formats.data()));
  VKL_CHECK(!formats.empty()) << "the window surface offers no formats (try --present copy)";
  // UNORM: the views are already display colours; an sRGB swapchain would brighten them.
  VkSurfaceFormatKHR chosen = formats.front();
  for (const auto& f : formats)
    if (f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) chosen = f;
  extent_ = caps.currentExtent.width != UINT32_MAX ? caps.currentExtent : VkExtent2D{uint32_t(width), uint32_t(height)};
  VkSwapchainCreateInfoKHR ci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  ci.surface = surface_;
  ci.minImageCount = caps.maxImageCount ? std::min(caps.minImageCount + 1, caps.maxImageCount) : caps.minImageCount + 1;
  ci.imageFormat = chosen.format;
  ci.imageColorSpace = chosen.colorSpace;
  ci.imageExtent = extent_;
  ci.imageArrayLayers = 1;
  ci.imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ci.preTransform = caps.currentTransform;
  ci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  ci.presentMode = VK_PRESENT_MODE_FIFO_KHR;  // always available
  ci.clipped = VK_TRUE;
  ci.oldSwapchain = handle_;
  VkSwapchainKHR created = VK_NULL_HANDLE;
  VKL_VK(vkCreateSwapchainKHR(ctx_.device(), &ci, nullptr, &created));
  destroySwapchain();
  handle_ = created;
  VKL_VK(vkGetSwapchainImagesKHR(ctx_.device(), handle_, &n, nullptr));
  images_.resize(n);
  VKL_VK(vkGetSwapchainImagesKHR(ctx_.device(), handle_, &n, images_.data()));
  return extent_;
}

void SwapchainPresenter::present(const gpu::Image2D& frame) {
  uint32_t index = 0;
  VkResult r = vkAcquireNextImageKHR(ctx_.device(), handle_, UINT64_MAX, VK_NULL_HANDLE, acquired_, &index);
  if (r == VK_ERROR_OUT_OF_DATE_KHR) return;  // resized: recreated next frame
  VKL_CHECK(r == VK_SUCCESS || r == VK_SUBOPTIMAL_KHR) << "vkAcquireNextImageKHR: " << gpu::resultName(r);
  VKL_VK(vkWaitForFences(ctx_.device(), 1, &acquired_, VK_TRUE, UINT64_MAX));
  VKL_VK(vkResetFences(ctx_.device(), 1, &acquired_));
  const VkImage target = images_[index], source = frame.handle();
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    gpu::recordLayoutTransition(cmd, target, VK_IMAGE_LAYOUT_UNDEFINED, kDst);
    VkImageBlit b{};
    b.srcSubresource = b.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    b.srcOffsets[1] = {int(frame.width()), int(frame.height()), 1};
    b.dstOffsets[1] = {int(extent_.width), int(extent_.height), 1};
    gpu::recordLayoutTransition(cmd, source, VK_IMAGE_LAYOUT_GENERAL, kSrc);
    vkCmdBlitImage(cmd, source, kSrc, target, kDst, 1, &b, VK_FILTER_NEAREST);
    gpu::recordLayoutTransition(cmd, source, kSrc, VK_IMAGE_LAYOUT_GENERAL);
    gpu::recordLayoutTransition(cmd, target, kDst, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR);
  });
  // The blit has completed (submitAndWait), so presenting needs no semaphore.
  VkPresentInfoKHR info{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  info.swapchainCount = 1;
  info.pSwapchains = &handle_;
  info.pImageIndices = &index;
  r = vkQueuePresentKHR(ctx_.queue(), &info);
  VKL_CHECK(r == VK_SUCCESS || r == VK_SUBOPTIMAL_KHR || r == VK_ERROR_OUT_OF_DATE_KHR)
      << "vkQueuePresentKHR: " << gpu::resultName(r);
}

void SwapchainPresenter::destroySwapchain() {
  if (handle_) vkDestroySwapchainKHR(ctx_.device(), handle_, nullptr);
  handle_ = VK_NULL_HANDLE;
}

}  // namespace vklabel::gui
