#pragma once
// Presenting through a Vulkan swapchain: the composed frame is blitted to a swapchain image.
#include <vulkan/vulkan.h>

#include <vector>

#include "core/gpu/context.h"
#include "gui/presenter.h"

struct GLFWwindow;

namespace vklabel::gui {

class SwapchainPresenter final : public Presenter {
 public:
  // `ctx` was made with GLFW's instance extensions and VK_KHR_swapchain. Throws vklabel::Error
  // when its queue cannot present to the window.
  SwapchainPresenter(const gpu::Context& ctx, GLFWwindow* window);
  ~SwapchainPresenter() override;
  SwapchainPresenter(const SwapchainPresenter&) = delete;
  SwapchainPresenter& operator=(const SwapchainPresenter&) = delete;

  VkExtent2D resize(int width, int height) override;
  void present(const gpu::Image2D& frame) override;

 private:
  void destroySwapchain();
  const gpu::Context& ctx_;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  VkSwapchainKHR handle_ = VK_NULL_HANDLE;
  VkExtent2D extent_{};
  std::vector<VkImage> images_;
  VkFence acquired_ = VK_NULL_HANDLE;
};

}  // namespace vklabel::gui
