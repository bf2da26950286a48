#include "gui/swapchain.h"

#include <algorithm>
#include <cstdint>

#include "core/gpu/check.h"
#include "core/types/error.h"

namespace vklabel::gui {

void Swapchain::create(int width, int height) {
  VkSurfaceCapabilitiesKHR caps;
  VKL_VK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(ctx.physicalDevice(), surface, &caps));
  VKL_CHECK(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT)
      << "the window's swapchain images cannot be blitted to on '" << ctx.info().name << "'";
  uint32_t n = 0;
  VKL_VK(vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physicalDevice(), surface, &n, nullptr));
  std::vector<VkSurfaceFormatKHR> formats(n);
  VKL_VK(vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physicalDevice(), surface, &n, formats.data()));
  VKL_CHECK(!formats.empty()) << "the window surface offers no formats";
  // UNORM: the views are already display colours; an sRGB swapchain would brighten them.
  VkSurfaceFormatKHR chosen = formats.front();
  for (const auto& f : formats)
    if (f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) chosen = f;
  format = chosen.format;
  extent = caps.currentExtent.width != UINT32_MAX ? caps.currentExtent : VkExtent2D{uint32_t(width), uint32_t(height)};
  VkSwapchainCreateInfoKHR ci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  ci.surface = surface;
  ci.minImageCount = caps.maxImageCount ? std::min(caps.minImageCount + 1, caps.maxImageCount) : caps.minImageCount + 1;
  ci.imageFormat = chosen.format;
  ci.imageColorSpace = chosen.colorSpace;
  ci.imageExtent = extent;
  ci.imageArrayLayers = 1;
  ci.imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ci.preTransform = caps.currentTransform;
  ci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  ci.presentMode = VK_PRESENT_MODE_FIFO_KHR;  // always available
  ci.clipped = VK_TRUE;
  ci.oldSwapchain = handle;
  VkSwapchainKHR created = VK_NULL_HANDLE;
  VKL_VK(vkCreateSwapchainKHR(ctx.device(), &ci, nullptr, &created));
  destroy();
  handle = created;
  VKL_VK(vkGetSwapchainImagesKHR(ctx.device(), handle, &n, nullptr));
  images.resize(n);
  VKL_VK(vkGetSwapchainImagesKHR(ctx.device(), handle, &n, images.data()));
}

void Swapchain::destroy() {
  if (handle) vkDestroySwapchainKHR(ctx.device(), handle, nullptr);
  handle = VK_NULL_HANDLE;
}

}  // namespace vklabel::gui
