#include "core/gpu/pipeline.h"

#include <utility>

#include "core/gpu/check.h"
#include "core/gpu/timing.h"
#include "shaders/common.h"

namespace vklabel::gpu {

namespace {
VkDescriptorType descriptorType(BindingKind kind) {
  switch (kind) {
    case BindingKind::StorageBuffer: return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    case BindingKind::StorageImage: return VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
    default: return VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
  }
}
struct TexelFormat {
  VkFormat format;
  uint32_t bytes;
};
TexelFormat texelFormat(BindingKind kind) {
  switch (kind) {
    case BindingKind::TexelFloat: return {VK_FORMAT_R32_SFLOAT, 4};
    case BindingKind::TexelVec4: return {VK_FORMAT_R32G32B32A32_SFLOAT, 16};
    case BindingKind::TexelUint: return {VK_FORMAT_R32_UINT, 4};
    case BindingKind::TexelUvec4: return {VK_FORMAT_R32G32B32A32_UINT, 16};
    default: return {VK_FORMAT_UNDEFINED, 0};
  }
}
}  // namespace

namespace detail {

VkDescriptorSetLayout createPushSetLayout(const Context& ctx, const std::vector<BindingKind>& bindings,
                                          VkShaderStageFlags stages) {
  std::vector<VkDescriptorSetLayoutBinding> lb;
  for (uint32_t i = 0; i < bindings.size(); ++i) {
    VkDescriptorSetLayoutBinding b{};
    b.binding = i;
    b.descriptorType = descriptorType(bindings[i]);
    b.descriptorCount = 1;
    b.stageFlags = stages;
    lb.push_back(b);
  }
  VkDescriptorSetLayoutCreateInfo dl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  dl.flags = VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR;
  dl.bindingCount = uint32_t(lb.size());
  dl.pBindings = lb.data();
  VkDescriptorSetLayout layout = VK_NULL_HANDLE;
  VKL_VK(vkCreateDescriptorSetLayout(ctx.device(), &dl, nullptr, &layout));
  return layout;
}

void pushDescriptors(const Context& ctx, VkCommandBuffer cmd, VkPipelineBindPoint point, VkPipelineLayout layout,
                     const std::vector<BindingKind>& bindings, std::initializer_list<Resource> resources,
                     const std::string& name) {
  VKL_CHECK(resources.size() == bindings.size())
      << "pipeline '" << name << "' takes " << bindings.size() << " resources, got " << resources.size();
  if (bindings.empty()) return;
  std::vector<VkWriteDescriptorSet> writes(resources.size());
  std::vector<VkDescriptorBufferInfo> buffers(resources.size());
  std::vector<VkDescriptorImageInfo> images(resources.size());
  std::vector<VkBufferView> texels(resources.size());
  uint32_t i = 0;
  for (const Resource& r : resources) {
    VkWriteDescriptorSet& w = writes[i];
    w = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstBinding = i;
    w.descriptorCount = 1;
    w.descriptorType = descriptorType(bindings[i]);
    if (bindings[i] == BindingKind::StorageBuffer) {
      VKL_CHECK(r.buffer) << "pipeline '" << name << "': binding " << i << " needs a buffer";
      buffers[i] = {r.buffer, 0, VK_WHOLE_SIZE};
      w.pBufferInfo = &buffers[i];
    } else if (bindings[i] == BindingKind::StorageImage) {
      VKL_CHECK(r.view) << "pipeline '" << name << "': binding " << i << " needs an image";
      images[i] = {VK_NULL_HANDLE, r.view, VK_IMAGE_LAYOUT_GENERAL};
      w.pImageInfo = &images[i];
    } else {
      VKL_CHECK(r.raw) << "pipeline '" << name << "': binding " << i << " needs a buffer (read as texels)";
      const TexelFormat t = texelFormat(bindings[i]);
      texels[i] = r.raw->texelView(t.format, t.bytes);
      w.pTexelBufferView = &texels[i];
    }
    ++i;
  }
  ctx.cmdPushDescriptorSet(cmd, point, layout, 0, uint32_t(writes.size()), writes.data());
}

Specialization::Specialization(const std::vector<SpecConstant>& constants) {
  for (const auto& sc : constants) {
    entries.push_back({sc.id, uint32_t(values.size() * sizeof(uint32_t)), sizeof(uint32_t)});
    values.push_back(sc.value);
  }
  info = {uint32_t(entries.size()), entries.data(), values.size() * sizeof(uint32_t), values.data()};
}

void createPushLayout(const Context& ctx, const std::string& name, const std::vector<BindingKind>& bindings,
                      VkShaderStageFlags stages, uint32_t push_bytes, VkDescriptorSetLayout& set_layout,
                      VkPipelineLayout& layout) {
  set_layout = createPushSetLayout(ctx, bindings, stages);
  VKL_CHECK(push_bytes <= ctx.limits().maxPushConstantsSize)
      << "'" << name << "' needs " << push_bytes << " bytes of push constants; device '" << ctx.info().name
      << "' allows " << ctx.limits().maxPushConstantsSize;
  VkPushConstantRange range{stages, 0, push_bytes};
  VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pl.setLayoutCount = 1;
  pl.pSetLayouts = &set_layout;
  pl.pushConstantRangeCount = push_bytes ? 1 : 0;
  pl.pPushConstantRanges = &range;
  VKL_VK(vkCreatePipelineLayout(ctx.device(), &pl, nullptr, &layout));
}

VkShaderModule createShaderModule(const Context& ctx, const ShaderCode& code) {
  VKL_CHECK(!code.words.empty()) << "shader '" << code.name << "' has no SPIR-V";
  VkShaderModuleCreateInfo mi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  mi.codeSize = code.words.size_bytes();
  mi.pCode = code.words.data();
  VkShaderModule module = VK_NULL_HANDLE;
  VKL_VK(vkCreateShaderModule(ctx.device(), &mi, nullptr, &module));
  return module;
}

}  // namespace detail

ComputePipeline::ComputePipeline(const Context& ctx, const ComputePipelineDesc& desc)
    : ctx_(&ctx), name_(desc.shader.name), profile_name_(desc.shader.name), bindings_(desc.bindings),
      push_bytes_(desc.push_constant_bytes) {
  for (const SpecConstant& c : desc.spec_constants)
    if (c.id == VKL_SPEC_VARIANT) profile_name_ += " [" + std::to_string(c.value) + "]";
  VkShaderModule module = VK_NULL_HANDLE;
  try {
    module = detail::createShaderModule(ctx, desc.shader);
    detail::createPushLayout(ctx, name_, bindings_, VK_SHADER_STAGE_COMPUTE_BIT, push_bytes_, set_layout_, layout_);
    const detail::Specialization spec(desc.spec_constants);
    VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    ci.stage.module = module;
    ci.stage.pName = "main";
    ci.stage.pSpecializationInfo = spec.get();
    ci.layout = layout_;
    VkResult r = vkCreateComputePipelines(ctx.device(), VK_NULL_HANDLE, 1, &ci, nullptr, &pipeline_);
    VKL_CHECK(r == VK_SUCCESS) << "cannot build compute pipeline '" << name_ << "': " << resultName(r);
  } catch (...) {
    if (module) vkDestroyShaderModule(ctx.device(), module, nullptr);
    release();
    throw;
  }
  vkDestroyShaderModule(ctx.device(), module, nullptr);
}

ComputePipeline::~ComputePipeline() { release(); }

template <typename Record>
void ComputePipeline::timed(VkCommandBuffer cmd, Record record) const {
  Profiler* const profiler = ctx_->profiler();
  if (profiler) profiler->beginDispatch(cmd, profile_name_);
  record();
  if (profiler) profiler->endDispatch(cmd);
}

void ComputePipeline::release() {
  if (!ctx_) return;
  if (pipeline_) vkDestroyPipeline(ctx_->device(), pipeline_, nullptr);
  if (layout_) vkDestroyPipelineLayout(ctx_->device(), layout_, nullptr);
  if (set_layout_) vkDestroyDescriptorSetLayout(ctx_->device(), set_layout_, nullptr);
  pipeline_ = VK_NULL_HANDLE;
  layout_ = VK_NULL_HANDLE;
  set_layout_ = VK_NULL_HANDLE;
}

ComputePipeline& ComputePipeline::operator=(ComputePipeline&& o) noexcept {
  if (this != &o) {
    release();
    ctx_ = std::exchange(o.ctx_, nullptr);
    name_ = std::move(o.name_);
    profile_name_ = std::move(o.profile_name_);
    bindings_ = std::move(o.bindings_);
    push_bytes_ = o.push_bytes_;
    set_layout_ = std::exchange(o.set_layout_, VK_NULL_HANDLE);
    layout_ = std::exchange(o.layout_, VK_NULL_HANDLE);
    pipeline_ = std::exchange(o.pipeline_, VK_NULL_HANDLE);
  }
  return *this;
}

void ComputePipeline::bind(VkCommandBuffer cmd, std::initializer_list<Resource> resources, const void* push,
                           uint32_t push_bytes) const {
  VKL_CHECK(push_bytes == push_bytes_) << "pipeline '" << name_ << "' takes " << push_bytes_
                                       << " bytes of push constants, got " << push_bytes;
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
  detail::pushDescriptors(*ctx_, cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, bindings_, resources, name_);
  if (push_bytes_) vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes_, push);
}

void ComputePipeline::dispatch(VkCommandBuffer cmd, std::initializer_list<Resource> resources, const void* push,
                               uint32_t push_bytes, uint32_t gx, uint32_t gy, uint32_t gz) const {
  bind(cmd, resources, push, push_bytes);
  timed(cmd, [&] { vkCmdDispatch(cmd, gx, gy, gz); });
}

void ComputePipeline::recordIndirect(VkCommandBuffer cmd, const RawBuffer& args, VkDeviceSize offset) const {
  timed(cmd, [&] { vkCmdDispatchIndirect(cmd, args.handle(), offset); });
}

}  // namespace vklabel::gpu
