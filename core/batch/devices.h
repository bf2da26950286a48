#pragma once
// Which Vulkan devices a local batch runs its workers on (`--devices`, docs/dataset.md). Takes
// the device list as plain data, so it is testable without Vulkan (the CLI fills it from
// gpu::listDevices()).
#include <cstdint>
#include <string>
#include <vector>

namespace vklabel::batch {

enum class DeviceKind { Discrete, Integrated, Cpu, Other };

struct AvailableDevice {
  uint32_t index = 0;  // Vulkan's, as `vklabel devices` lists it
  std::string name;
  DeviceKind kind = DeviceKind::Other;
};

struct WorkerDevice {
  std::string device_arg;  // `--device` of its workers: the Vulkan index, unambiguous between equal GPUs
  std::string label;       // "1:NVIDIA H100 80GB HBM3" (+ " #2" for a device listed again)
};

struct DeviceSelection {
  std::vector<WorkerDevice> devices;
  std::string note;  // why these, for the progress ("no GPU: on the CPU device ...")
};

// `request`: the --devices list, comma-separated entries, each an index (that device) or a
// case-insensitive name substring (every device whose name contains it); a device named twice
// gets two entries. Empty: `single` (--device / $VKLABEL_DEVICE) when given, else every
// discrete GPU, else every integrated one, else the CPU device. Throws vklabel::Error naming
// the entry and listing the devices when an entry matches none.
DeviceSelection selectDevices(const std::vector<AvailableDevice>& available, const std::string& request,
                              const std::string& single);

}  // namespace vklabel::batch
