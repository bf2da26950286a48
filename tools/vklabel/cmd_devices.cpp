// vklabel devices: what the Vulkan loader sees, and which device a run would use; with --sensors,
// the RGB-D sensors OpenNI2 sees and their modes.
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "core/capture/openni2_stream.h"
#include "core/gpu/context.h"
#include "tools/vklabel/commands.h"

namespace vklabel::cli {

namespace {

struct DevicesOptions {
  bool sensors = false;
};

void printModes(const char* what, const std::vector<capture::SensorMode>& modes) {
  std::printf("      %s:", what);
  if (modes.empty()) std::printf(" none");
  for (const auto& m : modes) std::printf(" %dx%d@%d (%s)", m.width, m.height, m.fps, m.pixel_format.c_str());
  std::printf("\n");
}

void listSensors() {
  const auto sensors = capture::listSensors();
  if (sensors.empty()) {
    std::printf("no OpenNI2 sensor found: is it plugged in, and may this user open it? (udev rules: "
                "docs/capture.md)\n");
    return;
  }
  for (size_t i = 0; i < sensors.size(); ++i) {
    const auto& s = sensors[i];
    std::printf("  [%zu] %s  (%s %s)\n", i, s.uri.c_str(), s.vendor.c_str(), s.name.c_str());
    printModes("depth", s.depth_modes);
    printModes("colour", s.color_modes);
    std::printf("      depth-to-colour registration: %s\n", s.registration ? "yes" : "no");
  }
  std::printf("URI for 'vklabel record URI OUT' (or 'first' for [0])\n");
}

}  // namespace

void registerDevices(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<DevicesOptions>();
  CLI::App* sub = app.add_subcommand("devices", "List Vulkan devices and the one vklabel would choose "
                                                "(--sensors: OpenNI2 RGB-D sensors)");
  sub->add_flag("--sensors", args->sensors, "List the RGB-D sensors OpenNI2 sees and their modes instead");
  sub->callback([&global, args] {
    if (args->sensors) return listSensors();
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
