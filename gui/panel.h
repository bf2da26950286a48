#pragma once
// The side panel and the help window of vklabel-annotate, drawn with Dear ImGui inside a frame
// (between ImGui::NewFrame and ImGui::Render): status, tools, the proposal, the library and object
// lists, the map colours. Its buttons call the same Annotator parts as the keys.
#include <cstddef>

#include "gui/annotator.h"

namespace vklabel::gui {

// filter: the library search box's text, kept by the caller between frames.
void drawPanel(Annotator& annotator, char* filter, size_t filter_size);

}  // namespace vklabel::gui
