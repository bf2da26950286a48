#include "core/batch/devices.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <sstream>

#include "core/types/error.h"

namespace vklabel::batch {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string listing(const std::vector<AvailableDevice>& available) {
  std::ostringstream os;
  for (const auto& d : available) os << " [" << d.index << "] " << d.name << ";";
  return os.str();
}

// The devices one entry names: an index that one, a name every device containing it.
std::vector<const AvailableDevice*> matches(const std::vector<AvailableDevice>& available, const std::string& entry,
                                            const char* option) {
  VKL_CHECK(!entry.empty()) << option << ": an empty entry (give indices or names separated by commas)";
  std::vector<const AvailableDevice*> out;
  const bool index = !entry.empty() && std::all_of(entry.begin(), entry.end(), [](unsigned char c) {
    return std::isdigit(c);
  });
  for (const auto& d : available)
    if (index ? std::to_string(d.index) == entry : lower(d.name).find(lower(entry)) != std::string::npos)
      out.push_back(&d);
  VKL_CHECK(!out.empty()) << option << ": no Vulkan device matches '" << entry << "'; devices:" << listing(available)
                          << " ('vklabel devices' lists them)";
  return out;
}

std::vector<const AvailableDevice*> ofKind(const std::vector<AvailableDevice>& available, DeviceKind kind) {
  std::vector<const AvailableDevice*> out;
  for (const auto& d : available)
    if (d.kind == kind) out.push_back(&d);
  return out;
}

}  // namespace

DeviceSelection selectDevices(const std::vector<AvailableDevice>& available, const std::string& request,
                              const std::string& single) {
  VKL_CHECK(!available.empty()) << "batch: no Vulkan device found: install a driver (Debian: mesa-vulkan-drivers "
                                   "for lavapipe, or your GPU vendor's driver)";
  DeviceSelection sel;
  std::vector<const AvailableDevice*> chosen;
  if (!request.empty()) {
    size_t start = 0;
    while (start <= request.size()) {
      const size_t end = std::min(request.find(',', start), request.size());
      for (const AvailableDevice* d : matches(available, request.substr(start, end - start), "--devices"))
        chosen.push_back(d);
      start = end + 1;
    }
    sel.note = "--devices " + request;
  } else if (!single.empty()) {
    chosen.push_back(matches(available, single, "--device")[0]);
    sel.note = "--device " + single + " (--devices for several)";
  } else if (!(chosen = ofKind(available, DeviceKind::Discrete)).empty()) {
    sel.note = "every discrete GPU";
  } else if (!(chosen = ofKind(available, DeviceKind::Integrated)).empty()) {
    sel.note = "no discrete GPU: every integrated GPU";
  } else if (const auto cpus = ofKind(available, DeviceKind::Cpu); !cpus.empty()) {
    chosen.push_back(cpus.front());
    sel.note = "no GPU: on the CPU device";
  } else {
    chosen.push_back(&available.front());
    sel.note = "no GPU: on the first device";
  }
  std::map<uint32_t, int> seen;
  for (const AvailableDevice* d : chosen) {
    const int n = ++seen[d->index];
    sel.devices.push_back({.device_arg = std::to_string(d->index),
                           .label = std::to_string(d->index) + ":" + d->name + (n > 1 ? " #" + std::to_string(n) : "")});
  }
  return sel;
}

}  // namespace vklabel::batch
