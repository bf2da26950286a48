#include "core/gpu/graphics.h"

#include "core/gpu/check.h"

namespace vklabel::gpu {

namespace {
bool isIntegerFormat(VkFormat f) {
  return f == VK_FORMAT_R32_UINT || f == VK_FORMAT_R16_UINT || f == VK_FORMAT_R8_UINT ||
         f == VK_FORMAT_R8G8B8A8_UINT;
}

// Cleared at the start of the pass and stored at its end. Images rest in GENERAL (see Image2D),
// so the pass starts and ends there.
VkAttachmentDescription clearedAttachment(VkFormat format) {
  return {.format = format,
          .samples = VK_SAMPLE_COUNT_1_BIT,
          .loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR,
          .storeOp = VK_ATTACHMENT_STORE_OP_STORE,
          .stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE,
          .stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE,
          .initialLayout = VK_IMAGE_LAYOUT_GENERAL,
          .finalLayout = VK_IMAGE_LAYOUT_GENERAL};
}
}  // namespace

RenderTarget::RenderTarget(const Context& ctx, uint32_t width, uint32_t height, std::vector<VkFormat> color,
                           VkFormat depth)
    : ctx_(ctx), width_(width), height_(height) {
  VKL_CHECK(width > 0 && height > 0 && width <= ctx.limits().maxFramebufferWidth &&
            height <= ctx.limits().maxFramebufferHeight)
      << "render target " << width << "x" << height << " exceeds the device limit "
      << ctx.limits().maxFramebufferWidth << "x" << ctx.limits().maxFramebufferHeight;
  std::vector<VkAttachmentDescription> atts;
  std::vector<VkAttachmentReference> color_refs;
  std::vector<VkImageView> views;
  for (VkFormat f : color) {
    color_.emplace_back(ctx, width, height, f, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT);
    color_refs.push_back({uint32_t(atts.size()), VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL});
    atts.push_back(clearedAttachment(f));
    views.push_back(color_.back().view());
  }
  VkAttachmentReference depth_ref{};
  if (depth != VK_FORMAT_UNDEFINED) {
    depth_.emplace(ctx, width, height, depth, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT);
    depth_ref = {uint32_t(atts.size()), VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    atts.push_back(clearedAttachment(depth));
    views.push_back(depth_->view());
  }
  VkSubpassDescription sub{};
  sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  sub.colorAttachmentCount = uint32_t(color_refs.size());
  sub.pColorAttachments = color_refs.data();
  sub.pDepthStencilAttachment = depth_ ? &depth_ref : nullptr;
  // Full dependencies in and out: earlier compute/transfer writes are visible to the pass, and
  // the pass's attachment and storage writes are visible to later compute/transfer/host reads.
  VkSubpassDependency deps[2]{};
  deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  deps[0].dstSubpass = 0;
  deps[0].srcStageMask = VK_PIPELINE_STAGE_ALL_COMMANDS_BIT;
  deps[0].dstStageMask = VK_PIPELINE_STAGE_ALL_GRAPHICS_BIT;
  deps[0].srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
  deps[0].dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
  deps[1].srcSubpass = 0;
  deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  deps[1].srcStageMask = VK_PIPELINE_STAGE_ALL_GRAPHICS_BIT;
  deps[1].dstStageMask = VK_PIPELINE_STAGE_ALL_COMMANDS_BIT;
  deps[1].srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
  deps[1].dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
  VkRenderPassCreateInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  rp.attachmentCount = uint32_t(atts.size());
  rp.pAttachments = atts.data();
  rp.subpassCount = 1;
  rp.pSubpasses = &sub;
  rp.dependencyCount = 2;
  rp.pDependencies = deps;
  VKL_VK(vkCreateRenderPass(ctx.device(), &rp, nullptr, &pass_));
  VkFramebufferCreateInfo fb{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  fb.renderPass = pass_;
  fb.attachmentCount = uint32_t(views.size());
  fb.pAttachments = views.data();
  fb.width = width;
  fb.height = height;
  fb.layers = 1;
  VkResult r = vkCreateFramebuffer(ctx.device(), &fb, nullptr, &framebuffer_);
  if (r != VK_SUCCESS) {
    vkDestroyRenderPass(ctx.device(), pass_, nullptr);
    VKL_FAIL() << "vkCreateFramebuffer failed: " << resultName(r);
  }
}

RenderTarget::~RenderTarget() {
  if (framebuffer_) vkDestroyFramebuffer(ctx_.device(), framebuffer_, nullptr);
  if (pass_) vkDestroyRenderPass(ctx_.device(), pass_, nullptr);
}

void RenderTarget::begin(VkCommandBuffer cmd, const float clear_color[4]) const {
  std::vector<VkClearValue> clears;
  for (const Image2D& c : color_) {
    VkClearValue v{};
    if (isIntegerFormat(c.format())) {
      for (int i = 0; i < 4; ++i) v.color.uint32[i] = clear_color ? uint32_t(clear_color[i]) : 0u;
    } else {
      for (int i = 0; i < 4; ++i) v.color.float32[i] = clear_color ? clear_color[i] : 0.0f;
    }
    clears.push_back(v);
  }
  if (depth_) {
    VkClearValue v{};
    v.depthStencil = {1.0f, 0};
    clears.push_back(v);
  }
  VkRenderPassBeginInfo bi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  bi.renderPass = pass_;
  bi.framebuffer = framebuffer_;
  bi.renderArea = {{0, 0}, {width_, height_}};
  bi.clearValueCount = uint32_t(clears.size());
  bi.pClearValues = clears.data();
  vkCmdBeginRenderPass(cmd, &bi, VK_SUBPASS_CONTENTS_INLINE);
  VkViewport vp{0.0f, 0.0f, float(width_), float(height_), 0.0f, 1.0f};
  VkRect2D sc{{0, 0}, {width_, height_}};
  vkCmdSetViewport(cmd, 0, 1, &vp);
  vkCmdSetScissor(cmd, 0, 1, &sc);
}

void RenderTarget::end(VkCommandBuffer cmd) const { vkCmdEndRenderPass(cmd); }

GraphicsPipeline::GraphicsPipeline(const Context& ctx, const RenderTarget& target, const GraphicsPipelineDesc& desc)
    : ctx_(ctx), name_(std::string(desc.vertex_shader.name) + "+" + std::string(desc.fragment_shader.name)), bindings_(desc.bindings),
      push_bytes_(desc.push_constant_bytes) {
  const VkShaderStageFlags stages = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
  VkShaderModule vs = VK_NULL_HANDLE, fs = VK_NULL_HANDLE;
  auto cleanup_modules = [&] {
    if (vs) vkDestroyShaderModule(ctx.device(), vs, nullptr);
    if (fs) vkDestroyShaderModule(ctx.device(), fs, nullptr);
  };
  try {
    vs = detail::createShaderModule(ctx, desc.vertex_shader);
    fs = detail::createShaderModule(ctx, desc.fragment_shader);
    detail::createPushLayout(ctx, name_, bindings_, stages, push_bytes_, set_layout_, layout_);

    const detail::Specialization spec(desc.spec_constants);
    VkPipelineShaderStageCreateInfo st[2]{};
    for (int i = 0; i < 2; ++i) {
      st[i].sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
      st[i].pName = "main";
      st[i].pSpecializationInfo = spec.get();
    }
    st[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
    st[0].module = vs;
    st[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
    st[1].module = fs;

    VkVertexInputBindingDescription vb{0, desc.vertex_stride, VK_VERTEX_INPUT_RATE_VERTEX};
    std::vector<VkVertexInputAttributeDescription> va;
    for (const auto& a : desc.attributes) va.push_back({a.location, 0, a.format, a.offset});
    VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vi.vertexBindingDescriptionCount = desc.vertex_stride ? 1 : 0;
    vi.pVertexBindingDescriptions = &vb;
    vi.vertexAttributeDescriptionCount = uint32_t(va.size());
    vi.pVertexAttributeDescriptions = va.data();
    VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    ia.topology = desc.topology;
    VkPipelineViewportStateCreateInfo vps{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    vps.viewportCount = 1;
    vps.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    rs.cullMode = desc.cull;
    // Camera y points down, so counter-clockwise object triangles appear clockwise on screen.
    rs.frontFace = VK_FRONT_FACE_CLOCKWISE;
    rs.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.depthTestEnable = desc.depth_test && target.hasDepth();
    ds.depthWriteEnable = desc.depth_test && target.hasDepth();
    ds.depthCompareOp = VK_COMPARE_OP_LESS;
    std::vector<VkPipelineColorBlendAttachmentState> blends(target.colorCount());
    for (size_t i = 0; i < blends.size(); ++i) {
      VkPipelineColorBlendAttachmentState& b = blends[i];
      b = {};
      const bool written = (desc.color_writes >> i) & 1u;
      b.colorWriteMask = written ? VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT |
                                       VK_COLOR_COMPONENT_A_BIT
                                 : 0;
      if (desc.blend && written) {
        b.blendEnable = VK_TRUE;
        b.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
        b.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
        b.colorBlendOp = VK_BLEND_OP_ADD;
        b.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
        b.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
        b.alphaBlendOp = VK_BLEND_OP_ADD;
      }
    }
    VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    cb.attachmentCount = uint32_t(blends.size());
    cb.pAttachments = blends.data();
    VkDynamicState dyn[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dy.dynamicStateCount = 2;
    dy.pDynamicStates = dyn;

    VkGraphicsPipelineCreateInfo ci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    ci.stageCount = 2;
    ci.pStages = st;
    ci.pVertexInputState = &vi;
    ci.pInputAssemblyState = &ia;
    ci.pViewportState = &vps;
    ci.pRasterizationState = &rs;
    ci.pMultisampleState = &ms;
    ci.pDepthStencilState = &ds;
    ci.pColorBlendState = &cb;
    ci.pDynamicState = &dy;
    ci.layout = layout_;
    ci.renderPass = target.renderPass();
    ci.subpass = 0;
    VkResult r = vkCreateGraphicsPipelines(ctx.device(), VK_NULL_HANDLE, 1, &ci, nullptr, &pipeline_);
    VKL_CHECK(r == VK_SUCCESS) << "cannot build graphics pipeline '" << name_ << "': " << resultName(r);
  } catch (...) {
    cleanup_modules();
    if (layout_) vkDestroyPipelineLayout(ctx.device(), layout_, nullptr);
    if (set_layout_) vkDestroyDescriptorSetLayout(ctx.device(), set_layout_, nullptr);
    throw;
  }
  cleanup_modules();
}

GraphicsPipeline::~GraphicsPipeline() {
  if (pipeline_) vkDestroyPipeline(ctx_.device(), pipeline_, nullptr);
  if (layout_) vkDestroyPipelineLayout(ctx_.device(), layout_, nullptr);
  if (set_layout_) vkDestroyDescriptorSetLayout(ctx_.device(), set_layout_, nullptr);
}

void GraphicsPipeline::bind(VkCommandBuffer cmd, std::initializer_list<Resource> resources) const {
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
  detail::pushDescriptors(ctx_, cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, bindings_, resources, name_);
}

void GraphicsPipeline::pushConstants(VkCommandBuffer cmd, const void* data, uint32_t bytes) const {
  VKL_CHECK(bytes == push_bytes_) << "pipeline '" << name_ << "' takes " << push_bytes_
                                  << " bytes of push constants, got " << bytes;
  vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, bytes, data);
}

}  // namespace vklabel::gpu
