#include "core/gpu/context.h"

#include <algorithm>
#include <chrono>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <utility>

#include "core/gpu/check.h"
#include "core/gpu/timing.h"

namespace vklabel::gpu {

const char* resultName(VkResult r) {
  switch (r) {
#define CASE(x) \
  case x:       \
    return #x;
    CASE(VK_SUCCESS)
    CASE(VK_NOT_READY)
    CASE(VK_TIMEOUT)
    CASE(VK_INCOMPLETE)
    CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    CASE(VK_ERROR_INITIALIZATION_FAILED)
    CASE(VK_ERROR_DEVICE_LOST)
    CASE(VK_ERROR_MEMORY_MAP_FAILED)
    CASE(VK_ERROR_LAYER_NOT_PRESENT)
    CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    CASE(VK_ERROR_TOO_MANY_OBJECTS)
    CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
#undef CASE
    default:
      return "VkResult (unlisted code)";
  }
}

const char* deviceTypeName(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
    default: return "other";
  }
}

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

bool hasLayer(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  return std::any_of(layers.begin(), layers.end(),
                     [&](const VkLayerProperties& l) { return std::strcmp(l.layerName, name) == 0; });
}

VkInstance createInstance(bool validation, const std::vector<std::string>& extra_extensions = {}) {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "vklabel";
  app.apiVersion = VK_API_VERSION_1_2;
  std::vector<const char*> layers, extensions;
  if (validation) {
    VKL_CHECK(hasLayer(kValidationLayer))
        << "validation requested but " << kValidationLayer
        << " is not installed (Debian package 'vulkan-validationlayers')";
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  for (const std::string& e : extra_extensions) extensions.push_back(e.c_str());
  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ci.pApplicationInfo = &app;
  ci.enabledLayerCount = uint32_t(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  ci.enabledExtensionCount = uint32_t(extensions.size());
  ci.ppEnabledExtensionNames = extensions.data();
  VkInstance instance = VK_NULL_HANDLE;
  VkResult r = vkCreateInstance(&ci, nullptr, &instance);
  VKL_CHECK(r == VK_SUCCESS) << "cannot create a Vulkan instance (" << resultName(r)
                             << "): is a Vulkan driver installed? (Debian: mesa-vulkan-drivers)"
                             << (extra_extensions.empty() ? "" : "; or an extra instance extension is missing");
  return instance;
}

// Blocks until `timeline` reaches `value`.
void waitTimeline(VkDevice device, VkSemaphore timeline, VkPhysicalDeviceType type, uint64_t value) {
  // A GPU runs a frame's submissions in well under a millisecond; a blocking wait then costs the
  // thread's sleep and wake-up on top. So on a GPU the CPU first polls the counter for up to
  // $VKLABEL_WAIT_SPIN_US microseconds (default 1000; 0: block at once). A CPU device never
  // polls: the polling thread would take a core from the device's own threads.
  static const long spin_us = [] {
    const char* env = std::getenv("VKLABEL_WAIT_SPIN_US");
    return env && *env ? std::max(0L, std::strtol(env, nullptr, 10)) : 1000L;
  }();
  if (type != VK_PHYSICAL_DEVICE_TYPE_CPU && spin_us > 0) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(spin_us);
    uint64_t reached = 0;
    do {
      VKL_VK(vkGetSemaphoreCounterValue(device, timeline, &reached));
      if (reached >= value) return;
    } while (std::chrono::steady_clock::now() < until);
  }
  VkSemaphoreWaitInfo wi{VK_STRUCTURE_TYPE_SEMAPHORE_WAIT_INFO};
  wi.semaphoreCount = 1;
  wi.pSemaphores = &timeline;
  wi.pValues = &value;
  VKL_VK(vkWaitSemaphores(device, &wi, UINT64_MAX));
}

int computeQueueFamily(VkPhysicalDevice pd) {
  uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
  std::vector<VkQueueFamilyProperties> fams(n);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, fams.data());
  // Prefer a family with graphics + compute: the label rasteriser shares the queue.
  for (uint32_t i = 0; i < n; ++i)
    if ((fams[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) && (fams[i].queueFlags & VK_QUEUE_COMPUTE_BIT))
      return int(i);
  for (uint32_t i = 0; i < n; ++i)
    if (fams[i].queueFlags & VK_QUEUE_COMPUTE_BIT) return int(i);
  return -1;
}

DeviceInfo describe(VkPhysicalDevice pd, uint32_t index) {
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props.pNext = &driver;
  vkGetPhysicalDeviceProperties2(pd, &props);
  VkPhysicalDeviceMemoryProperties mem;
  vkGetPhysicalDeviceMemoryProperties(pd, &mem);
  DeviceInfo info;
  info.index = index;
  info.name = props.properties.deviceName;
  info.type = props.properties.deviceType;
  info.api_version = props.properties.apiVersion;
  info.driver = std::string(driver.driverName) + " " + driver.driverInfo;
  for (uint32_t h = 0; h < mem.memoryHeapCount; ++h)
    if (mem.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
      info.device_local_bytes = std::max<uint64_t>(info.device_local_bytes, mem.memoryHeaps[h].size);
  info.timestamp_period_ns = props.properties.limits.timestampPeriod;
  if (info.api_version >= VK_API_VERSION_1_2) {  // older devices are refused; their features stay unasked
    VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    features.pNext = &f12;
    vkGetPhysicalDeviceFeatures2(pd, &features);
    info.int64 = features.features.shaderInt64;
    info.int64_atomics = info.int64 && f12.shaderBufferInt64Atomics;
  }
  int fam = computeQueueFamily(pd);
  if (fam >= 0) {
    uint32_t n = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
    std::vector<VkQueueFamilyProperties> fams(n);
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, fams.data());
    info.timestamps = fams[fam].timestampValidBits > 0;
  }
  return info;
}

std::vector<VkPhysicalDevice> physicalDevices(VkInstance instance) {
  uint32_t n = 0;
  VKL_VK(vkEnumeratePhysicalDevices(instance, &n, nullptr));
  std::vector<VkPhysicalDevice> pds(n);
  VKL_VK(vkEnumeratePhysicalDevices(instance, &n, pds.data()));
  return pds;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

}  // namespace

std::vector<DeviceInfo> listDevices() {
  VkInstance instance = createInstance(false);
  std::vector<DeviceInfo> out;
  try {
    auto pds = physicalDevices(instance);
    for (uint32_t i = 0; i < pds.size(); ++i) out.push_back(describe(pds[i], i));
  } catch (...) {
    vkDestroyInstance(instance, nullptr);
    throw;
  }
  vkDestroyInstance(instance, nullptr);
  return out;
}

uint32_t chooseDevice(const std::vector<DeviceInfo>& devices, const std::string& request) {
  VKL_CHECK(!devices.empty()) << "no Vulkan device found: install a driver (Debian: mesa-vulkan-drivers "
                                 "for lavapipe, or your GPU vendor's driver)";
  auto listing = [&] {
    std::ostringstream os;
    for (const auto& d : devices) os << " [" << d.index << "] " << d.name << ";";
    return os.str();
  };
  if (!request.empty()) {
    if (std::all_of(request.begin(), request.end(), [](unsigned char c) { return std::isdigit(c); })) {
      uint32_t idx = uint32_t(std::stoul(request));
      VKL_CHECK(idx < devices.size()) << "device index " << idx << " out of range; devices:" << listing();
      return idx;
    }
    for (const auto& d : devices)
      if (lower(d.name).find(lower(request)) != std::string::npos) return d.index;
    VKL_FAIL() << "no Vulkan device matches '" << request << "'; devices:" << listing();
  }
  for (VkPhysicalDeviceType t : {VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU})
    for (const auto& d : devices)
      if (d.type == t) return d.index;
  return devices.front().index;
}

VKAPI_ATTR VkBool32 VKAPI_CALL Context::onValidation(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                     VkDebugUtilsMessageTypeFlagsEXT,
                                                     const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                     void* user) {
  auto* self = static_cast<Context*>(user);
  std::string msg = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error: " : "warning: ";
  msg += data->pMessage ? data->pMessage : "";
  std::lock_guard<std::mutex> lock(self->log_mutex_);
  self->validation_log_.push_back(std::move(msg));
  return VK_FALSE;
}

Context::Context(const ContextOptions& options) {
  instance_ = createInstance(options.validation, options.instance_extensions);
  try {
    if (options.validation) {
      VkDebugUtilsMessengerCreateInfoEXT mi{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
      mi.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
      mi.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                       VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
      mi.pfnUserCallback = &Context::onValidation;
      mi.pUserData = this;
      auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
      VKL_CHECK(create) << "vkCreateDebugUtilsMessengerEXT is unavailable";
      VKL_VK(create(instance_, &mi, nullptr, &messenger_));
    }
    auto pds = physicalDevices(instance_);
    std::vector<DeviceInfo> infos;
    for (uint32_t i = 0; i < pds.size(); ++i) infos.push_back(describe(pds[i], i));
    std::string request = options.device;
    if (request.empty())
      if (const char* env = std::getenv("VKLABEL_DEVICE")) request = env;
    uint32_t idx = chooseDevice(infos, request);
    physical_ = pds[idx];
    info_ = infos[idx];
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(physical_, &props);
    limits_ = props.limits;
    vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
    VKL_CHECK(info_.api_version >= VK_API_VERSION_1_2)
        << "device '" << info_.name << "' supports only Vulkan " << VK_API_VERSION_MAJOR(info_.api_version) << "."
        << VK_API_VERSION_MINOR(info_.api_version) << "; vklabel needs 1.2";
    int fam = computeQueueFamily(physical_);
    VKL_CHECK(fam >= 0) << "device '" << info_.name << "' has no compute queue";
    queue_family_ = uint32_t(fam);

    float priority = 1.0f;
    VkDeviceQueueCreateInfo qi{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qi.queueFamilyIndex = queue_family_;
    qi.queueCount = 1;
    qi.pQueuePriorities = &priority;
    // Push descriptors keep the pipeline layer free of descriptor-pool bookkeeping.
    std::vector<const char*> extensions = {VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME};
    for (const std::string& e : options.device_extensions) extensions.push_back(e.c_str());
    VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
    VkPhysicalDeviceFeatures2 supported{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    supported.pNext = &f12;
    vkGetPhysicalDeviceFeatures2(physical_, &supported);
    VkPhysicalDeviceVulkan12Features want12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
    want12.scalarBlockLayout = f12.scalarBlockLayout;
    want12.hostQueryReset = f12.hostQueryReset;
    want12.shaderBufferInt64Atomics = f12.shaderBufferInt64Atomics;
    want12.timelineSemaphore = VK_TRUE;  // required of every Vulkan 1.2 device
    VkPhysicalDeviceFeatures2 want{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    want.pNext = &want12;
    want.features.shaderInt64 = supported.features.shaderInt64;
    want.features.fragmentStoresAndAtomics = supported.features.fragmentStoresAndAtomics;
    // Per-attachment blend state (GraphicsPipelineDesc::color_writes).
    want.features.independentBlend = supported.features.independentBlend;
    VkDeviceCreateInfo di{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    di.pNext = &want;
    di.queueCreateInfoCount = 1;
    di.pQueueCreateInfos = &qi;
    di.enabledExtensionCount = uint32_t(extensions.size());
    di.ppEnabledExtensionNames = extensions.data();
    VkResult r = vkCreateDevice(physical_, &di, nullptr, &device_);
    std::string wanted;
    for (const char* e : extensions) wanted += std::string(" ") + e;
    VKL_CHECK(r == VK_SUCCESS) << "cannot create a Vulkan device on '" << info_.name << "' (" << resultName(r)
                               << "); required extensions:" << wanted;
    vkGetDeviceQueue(device_, queue_family_, 0, &queue_);
    cmdPushDescriptorSet =
        reinterpret_cast<PFN_vkCmdPushDescriptorSetKHR>(vkGetDeviceProcAddr(device_, "vkCmdPushDescriptorSetKHR"));
    VKL_CHECK(cmdPushDescriptorSet) << "vkCmdPushDescriptorSetKHR is unavailable on '" << info_.name << "'";
    VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pi.queueFamilyIndex = queue_family_;
    VKL_VK(vkCreateCommandPool(device_, &pi, nullptr, &pool_));
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = pool_;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VKL_VK(vkAllocateCommandBuffers(device_, &ai, &cmd_));
    VkSemaphoreTypeCreateInfo ti{VK_STRUCTURE_TYPE_SEMAPHORE_TYPE_CREATE_INFO};
    ti.semaphoreType = VK_SEMAPHORE_TYPE_TIMELINE;
    ti.initialValue = 0;
    VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    si.pNext = &ti;
    VKL_VK(vkCreateSemaphore(device_, &si, nullptr, &timeline_));
  } catch (...) {
    release();
    throw;
  }
}

Context::~Context() { release(); }

void Context::release() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    if (timeline_) vkDestroySemaphore(device_, timeline_, nullptr);
    if (pool_) vkDestroyCommandPool(device_, pool_, nullptr);  // frees cmd_
    vkDestroyDevice(device_, nullptr);
    device_ = VK_NULL_HANDLE;
  }
  if (messenger_) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance_, messenger_, nullptr);
    messenger_ = VK_NULL_HANDLE;
  }
  if (instance_) vkDestroyInstance(instance_, nullptr);
  instance_ = VK_NULL_HANDLE;
}

uint32_t Context::findMemoryType(uint32_t type_bits, VkMemoryPropertyFlags required,
                                 VkMemoryPropertyFlags preferred) const {
  int fallback = -1;
  for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i) {
    if (!(type_bits & (1u << i))) continue;
    VkMemoryPropertyFlags f = memory_.memoryTypes[i].propertyFlags;
    if ((f & required) != required) continue;
    if ((f & preferred) == preferred) return i;
    if (fallback < 0) fallback = int(i);
  }
  VKL_CHECK(fallback >= 0) << "no Vulkan memory type with flags " << required << " on '" << info_.name << "'";
  return uint32_t(fallback);
}

VkMemoryPropertyFlags Context::memoryTypeFlags(uint32_t type) const {
  return memory_.memoryTypes[type].propertyFlags;
}

void Context::submitAndWait(const std::function<void(VkCommandBuffer)>& record, const char* label) const {
  std::lock_guard<std::mutex> lock(submit_mutex_);
  Profiler* const timing = label && profiler_ && profiler_->supported() ? profiler_ : nullptr;
  // The last submission has completed (it was waited for), so its command buffer can be reset.
  VKL_VK(vkResetCommandBuffer(cmd_, 0));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VKL_VK(vkBeginCommandBuffer(cmd_, &bi));
  if (timing) timing->beginSubmission(cmd_, label);
  try {
    record(cmd_);
  } catch (...) {
    if (timing) timing->cancelSubmission();
    vkEndCommandBuffer(cmd_);
    throw;
  }
  if (timing) timing->endSubmission(cmd_);
  VKL_VK(vkEndCommandBuffer(cmd_));
  const uint64_t value = timeline_value_ + 1;
  VkTimelineSemaphoreSubmitInfo ts{VK_STRUCTURE_TYPE_TIMELINE_SEMAPHORE_SUBMIT_INFO};
  ts.signalSemaphoreValueCount = 1;
  ts.pSignalSemaphoreValues = &value;
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.pNext = &ts;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd_;
  si.signalSemaphoreCount = 1;
  si.pSignalSemaphores = &timeline_;
  VKL_VK(vkQueueSubmit(queue_, 1, &si, VK_NULL_HANDLE));
  ++submits_;
  timeline_value_ = value;
  waitTimeline(device_, timeline_, info_.type, value);
  ++waits_;
  if (timing) timing->collect();
}

void Context::markStage(VkCommandBuffer cmd, const char* label) const {
  if (profiler_) profiler_->markStage(cmd, label);
}

void Context::submit(VkCommandBuffer cmd, VkFence fence) const {
  std::lock_guard<std::mutex> lock(submit_mutex_);
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  VKL_VK(vkQueueSubmit(queue_, 1, &si, fence));
  ++submits_;
}

InFlightCommands::InFlightCommands(const Context& ctx) : ctx_(&ctx) {
  try {
    VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pi.queueFamilyIndex = ctx.queueFamily();
    VKL_VK(vkCreateCommandPool(ctx.device(), &pi, nullptr, &pool_));
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = pool_;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VKL_VK(vkAllocateCommandBuffers(ctx.device(), &ai, &cmd_));
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VKL_VK(vkCreateFence(ctx.device(), &fi, nullptr, &fence_));
  } catch (...) {
    release();
    throw;
  }
}

InFlightCommands::~InFlightCommands() { release(); }

InFlightCommands& InFlightCommands::operator=(InFlightCommands&& o) noexcept {
  if (this != &o) {
    release();
    ctx_ = std::exchange(o.ctx_, nullptr);
    pool_ = std::exchange(o.pool_, VK_NULL_HANDLE);
    cmd_ = std::exchange(o.cmd_, VK_NULL_HANDLE);
    fence_ = std::exchange(o.fence_, VK_NULL_HANDLE);
    pending_ = std::exchange(o.pending_, false);
  }
  return *this;
}

void InFlightCommands::release() {
  if (!ctx_) return;
  // The command buffer and fence may still be in use by the GPU: wait before destroying them.
  if (pending_ && fence_) vkWaitForFences(ctx_->device(), 1, &fence_, VK_TRUE, UINT64_MAX);
  if (fence_) vkDestroyFence(ctx_->device(), fence_, nullptr);
  if (pool_) vkDestroyCommandPool(ctx_->device(), pool_, nullptr);  // frees cmd_
  ctx_ = nullptr;
  pool_ = VK_NULL_HANDLE;
  cmd_ = VK_NULL_HANDLE;
  fence_ = VK_NULL_HANDLE;
  pending_ = false;
}

void InFlightCommands::submit(const std::function<void(VkCommandBuffer)>& record) {
  wait();
  VKL_VK(vkResetCommandBuffer(cmd_, 0));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VKL_VK(vkBeginCommandBuffer(cmd_, &bi));
  record(cmd_);
  VKL_VK(vkEndCommandBuffer(cmd_));
  VKL_VK(vkResetFences(ctx_->device(), 1, &fence_));
  ctx_->submit(cmd_, fence_);
  pending_ = true;
}

void InFlightCommands::wait() const {
  if (!pending_) return;
  VKL_VK(vkWaitForFences(ctx_->device(), 1, &fence_, VK_TRUE, UINT64_MAX));
  ++ctx_->waits_;
  pending_ = false;
}

std::vector<std::string> Context::validationMessages() const {
  std::lock_guard<std::mutex> lock(log_mutex_);
  return validation_log_;
}

}  // namespace vklabel::gpu
