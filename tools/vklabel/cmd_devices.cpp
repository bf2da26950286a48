// vklabel devices: what the Vulkan loader sees, and which device a run would use.
#include <cstdio>
#include <cstdlib>

#include "core/gpu/context.h"
#include "tools/vklabel/commands.h"

namespace vklabel::cli {

void registerDevices(CLI::App& app, const GlobalOptions& global) {
  CLI::App* sub = app.add_subcommand("devices", "List Vulkan devices and the one vklabel would choose");
  sub->callback([&global] {
    const auto devices = gpu::listDevices();
    std::string request = global.device;
    if (request.empty())
      if (const char* env = std::getenv("VKLABEL_DEVICE")) request = env;
    const uint32_t chosen = gpu::chooseDevice(devices, request);
    for (const auto& d : devices) {
      std::printf("%c [%u] %s\n", d.index == chosen ? '*' : ' ', d.index, d.name.c_str());
      std::printf("      type %s, Vulkan %u.%u.%u, driver %s\n", gpu::deviceTypeName(d.type),
                  VK_API_VERSION_MAJOR(d.api_version), VK_API_VERSION_MINOR(d.api_version),
                  VK_API_VERSION_PATCH(d.api_version), d.driver.c_str());
      std::printf("      %.1f GiB device-local memory, timestamps %s, 64-bit atomics %s (fusion needs them)\n",
                  double(d.device_local_bytes) / (1 << 30), d.timestamps ? "yes" : "no",
                  d.int64_atomics ? "yes" : "no");
    }
    std::printf("* = chosen (%s)\n", request.empty() ? "automatic: discrete GPU first, else lavapipe"
                                                     : ("--device/VKLABEL_DEVICE '" + request + "'").c_str());
  });
}

}  // namespace vklabel::cli
