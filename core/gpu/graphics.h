#pragma once
// Graphics pipelines for offscreen rasterisation (label rendering, synthetic RGB-D, GUI views).
// A RenderTarget owns a render pass + framebuffer over Image2D attachments, or over no
// attachment at all (fragment shaders that only write storage buffers). Resources are bound with
// push descriptors, as for compute.
#include <vulkan/vulkan.h>

#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "core/gpu/context.h"
#include "core/gpu/image.h"
#include "core/gpu/pipeline.h"

namespace vklabel::gpu {

class RenderTarget {
 public:
  // color: formats of the colour attachments (may be empty); depth: VK_FORMAT_D32_SFLOAT or
  // VK_FORMAT_UNDEFINED. With no attachments at all, width/height give the render area.
  RenderTarget(const Context& ctx, uint32_t width, uint32_t height, std::vector<VkFormat> color,
               VkFormat depth = VK_FORMAT_UNDEFINED);
  ~RenderTarget();
  RenderTarget(const RenderTarget&) = delete;
  RenderTarget& operator=(const RenderTarget&) = delete;

  VkRenderPass renderPass() const { return pass_; }
  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  const Image2D& color(size_t i) const { return color_[i]; }
  size_t colorCount() const { return color_.size(); }
  bool hasDepth() const { return depth_.has_value(); }

  // Begins the pass, clearing colour attachments to `clear_color` (as floats or uints by
  // format) and depth to 1; sets viewport and scissor to the whole target.
  void begin(VkCommandBuffer cmd, const float clear_color[4] = nullptr) const;
  void end(VkCommandBuffer cmd) const;

 private:
  const Context& ctx_;
  uint32_t width_, height_;
  std::vector<Image2D> color_;
  std::optional<Image2D> depth_;
  VkRenderPass pass_ = VK_NULL_HANDLE;
  VkFramebuffer framebuffer_ = VK_NULL_HANDLE;
};

struct VertexAttribute {
  uint32_t location;
  VkFormat format;
  uint32_t offset;
};

struct GraphicsPipelineDesc {
  ShaderCode vertex_shader;
  ShaderCode fragment_shader;
  uint32_t vertex_stride = 0;   // one interleaved vertex buffer at binding 0 (0 = none)
  std::vector<VertexAttribute> attributes;
  std::vector<BindingKind> bindings;  // descriptor set 0, visible to both stages
  uint32_t push_constant_bytes = 0;   // visible to both stages
  std::vector<SpecConstant> spec_constants;  // applied to both stages
  VkPrimitiveTopology topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkCullModeFlags cull = VK_CULL_MODE_NONE;
  bool depth_test = false;
  bool blend = false;  // straight alpha blending on every colour attachment
  // Bit i set: colour attachment i is written. A transparent pass over an id/position target
  // leaves the non-blendable attachments as they are.
  uint32_t color_writes = ~0u;
};

class GraphicsPipeline {
 public:
  GraphicsPipeline(const Context& ctx, const RenderTarget& target, const GraphicsPipelineDesc& desc);
  ~GraphicsPipeline();
  GraphicsPipeline(const GraphicsPipeline&) = delete;
  GraphicsPipeline& operator=(const GraphicsPipeline&) = delete;

  // Binds pipeline and resources; then draw with vkCmdDraw*/ drawIndexed().
  void bind(VkCommandBuffer cmd, std::initializer_list<Resource> resources) const;
  void pushConstants(VkCommandBuffer cmd, const void* data, uint32_t bytes) const;
  template <typename P>
  void pushConstants(VkCommandBuffer cmd, const P& p) const {
    pushConstants(cmd, &p, sizeof(P));
  }

 private:
  const Context& ctx_;
  std::string name_;
  std::vector<BindingKind> bindings_;
  uint32_t push_bytes_ = 0;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
};

}  // namespace vklabel::gpu
