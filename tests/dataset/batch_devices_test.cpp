// Which devices a local batch runs on (--devices), from an injected device list: no Vulkan.
#include <gtest/gtest.h>

#include "core/batch/devices.h"
#include "core/types/error.h"

namespace vklabel::batch {
namespace {

const std::vector<AvailableDevice> kEightGpus = [] {
  std::vector<AvailableDevice> d;
  for (uint32_t k = 0; k < 8; ++k) d.push_back({k, "NVIDIA H100 80GB HBM3", DeviceKind::Discrete});
  d.push_back({8, "llvmpipe (LLVM 15.0.7, 256 bits)", DeviceKind::Cpu});
  return d;
}();
const std::vector<AvailableDevice> kLaptop = {{0, "Intel(R) UHD Graphics", DeviceKind::Integrated},
                                              {1, "llvmpipe (LLVM 15.0.7, 256 bits)", DeviceKind::Cpu}};
const std::vector<AvailableDevice> kCpuOnly = {{0, "llvmpipe (LLVM 15.0.7, 256 bits)", DeviceKind::Cpu}};

std::vector<std::string> args(const DeviceSelection& s) {
  std::vector<std::string> out;
  for (const auto& d : s.devices) out.push_back(d.device_arg);
  return out;
}

std::string errorOf(const std::vector<AvailableDevice>& available, const std::string& request) {
  try {
    selectDevices(available, request, "");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(BatchDevices, DefaultIsEveryDiscreteGpuElseTheCpuDevice) {
  const DeviceSelection gpus = selectDevices(kEightGpus, "", "");
  EXPECT_EQ(args(gpus), (std::vector<std::string>{"0", "1", "2", "3", "4", "5", "6", "7"})) << "not lavapipe";
  EXPECT_EQ(gpus.devices[3].label, "3:NVIDIA H100 80GB HBM3");
  EXPECT_EQ(gpus.note, "every discrete GPU");
  EXPECT_EQ(args(selectDevices(kLaptop, "", "")), std::vector<std::string>{"0"});
  const DeviceSelection cpu = selectDevices(kCpuOnly, "", "");
  EXPECT_EQ(args(cpu), std::vector<std::string>{"0"});
  EXPECT_EQ(cpu.note, "no GPU: on the CPU device");
}

TEST(BatchDevices, ListedByIndexOrNameInTheGivenOrder) {
  EXPECT_EQ(args(selectDevices(kEightGpus, "5,2", "")), (std::vector<std::string>{"5", "2"}));
  EXPECT_EQ(args(selectDevices(kEightGpus, "h100", "")).size(), 8u) << "a name takes every device it matches";
  EXPECT_EQ(args(selectDevices(kEightGpus, "llvmpipe", "")), std::vector<std::string>{"8"});
  // --device (or $VKLABEL_DEVICE) alone: that one device; --devices wins over it.
  EXPECT_EQ(args(selectDevices(kEightGpus, "", "4")), std::vector<std::string>{"4"});
  EXPECT_EQ(args(selectDevices(kEightGpus, "", "H100")), std::vector<std::string>{"0"});
  EXPECT_EQ(args(selectDevices(kEightGpus, "1,2", "llvmpipe")), (std::vector<std::string>{"1", "2"}));
}

TEST(BatchDevices, ADeviceListedTwiceIsTwoEntries) {
  const DeviceSelection s = selectDevices(kCpuOnly, "llvmpipe,llvmpipe", "");
  EXPECT_EQ(args(s), (std::vector<std::string>{"0", "0"}));
  EXPECT_EQ(s.devices[0].label, "0:llvmpipe (LLVM 15.0.7, 256 bits)");
  EXPECT_EQ(s.devices[1].label, "0:llvmpipe (LLVM 15.0.7, 256 bits) #2");
}

TEST(BatchDevices, BadEntriesNameTheEntryAndListTheDevices) {
  EXPECT_EQ(errorOf(kLaptop, "H100"),
            "--devices: no Vulkan device matches 'H100'; devices: [0] Intel(R) UHD Graphics; [1] llvmpipe (LLVM "
            "15.0.7, 256 bits); ('vklabel devices' lists them)");
  EXPECT_NE(errorOf(kLaptop, "0,7").find("no Vulkan device matches '7'"), std::string::npos);
  EXPECT_NE(errorOf(kLaptop, "0,,1").find("--devices: an empty entry"), std::string::npos);
  EXPECT_NE(errorOf({}, "").find("no Vulkan device found"), std::string::npos);
}

}  // namespace
}  // namespace vklabel::batch
