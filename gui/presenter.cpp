#include "gui/presenter.h"

namespace vklabel::gui {

const std::map<std::string, PresentMode>& presentModeNames() {
  static const std::map<std::string, PresentMode> names{
      {"auto", PresentMode::automatic}, {"swapchain", PresentMode::swapchain}, {"copy", PresentMode::x11_copy}};
  return names;
}

const char* presentModeName(PresentMode mode) {
  for (const auto& [name, m] : presentModeNames())
    if (m == mode) return name.c_str();
  return "?";
}

}  // namespace vklabel::gui
