#include "gui/panel.h"

#include <imgui.h>

#include <algorithm>
#include <functional>
#include <initializer_list>

namespace vklabel::gui {

namespace {

struct PanelButton {
  const char* label;
  std::function<void()> action;
};

// Buttons side by side; a pressed one runs its action at once, as a key would.
void buttonRow(std::initializer_list<PanelButton> row) {
  bool first = true;
  for (const PanelButton& b : row) {
    if (!first) ImGui::SameLine();
    first = false;
    if (ImGui::Button(b.label)) b.action();
  }
}

const char* kHelp[][2] = {
    {"T", "table: click a table point"},
    {"3", "3 clicks: 3 object points in the map, 3 on the mesh"},
    {"1", "1 click: one object point in the map"},
    {"Enter", "accept the proposal (saved at once)"},
    {"R / Backspace", "retry: clear clicks and proposal"},
    {"U / Ctrl+Z", "undo (clicks, proposal, saved changes)"},
    {"gizmo (left drag)", "on the proposal or the selected object: arrows move along the axis, rings turn about it"},
    {"Arrows, PgUp/PgDn", "nudge the proposal or the selected object 5 mm (table frame)"},
    {"Q / E", "turn it 5 degrees about the table normal"},
    {"I", "re-run ICP from the moved pose"},
    {"Delete", "delete the selected object"},
    {"N", "rename: selected object becomes the chosen mesh"},
    {"S", "save the objects file again"},
    {"V", "label review on/off;  [ ] previous/next frame"},
    {"M", "map colours: RGB / normals / confidence (blue: unstable, yellow to red: stable)"},
    {"Escape", "leave the current tool"},
    {"H / F1", "this help"},
    {"mouse", "left: click/pick, right drag: orbit, middle drag: pan, wheel: zoom"},
};

// The confidence ramp (gui::confidenceColor) as a bar, the stable threshold C marked.
void drawConfidenceLegend(float stable) {
  const ImVec2 p = ImGui::GetCursorScreenPos();
  const float w = ImGui::GetContentRegionAvail().x, h = 14.0f, at_c = w / VKL_CONF_TOP;
  const auto color = [&](float c) {
    const Eigen::Vector3f rgb = confidenceColor(c, stable);
    return ImU32(ImColor(rgb.x(), rgb.y(), rgb.z()));
  };
  ImDrawList* d = ImGui::GetWindowDrawList();
  // Both ramps are linear, so two gradients draw them exactly.
  d->AddRectFilledMultiColor(p, ImVec2(p.x + at_c, p.y + h), color(0), color(0.999f * stable), color(0.999f * stable),
                             color(0));
  d->AddRectFilledMultiColor(ImVec2(p.x + at_c, p.y), ImVec2(p.x + w, p.y + h), color(stable),
                             color(VKL_CONF_TOP * stable), color(VKL_CONF_TOP * stable), color(stable));
  d->AddLine(ImVec2(p.x + at_c, p.y - 2), ImVec2(p.x + at_c, p.y + h + 2), IM_COL32(255, 255, 255, 255), 2.0f);
  ImGui::Dummy(ImVec2(w, h));
  ImGui::Text("0          stable from %g          %g and more", stable, VKL_CONF_TOP * stable);
}

}  // namespace

void drawPanel(Annotator& a, char* filter, size_t filter_size) {
  Tools& tools = a.tools();
  Views& views = a.views();
  const Document& doc = a.document();
  const Layout& l = views.layout();
  ImGui::SetNextWindowPos(ImVec2(float(l.panel.x), 0));
  ImGui::SetNextWindowSize(ImVec2(float(l.panel.width), float(l.panel.height)));
  ImGui::Begin("vklabel-annotate", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  ImGui::TextWrapped("%s", a.status().c_str());
  ImGui::Separator();
  buttonRow({{"Table (T)", [&] { tools.setTool(Tool::Table); }},
             {"3 clicks (3)", [&] { tools.setTool(Tool::ThreeClick); }},
             {"1 click (1)", [&] { tools.setTool(Tool::OneClick); }},
             {views.reviewing() ? "Map (V)" : "Review (V)", [&] { views.setReview(!views.reviewing()); }}});
  if (views.reviewing() && doc.frameCount() > 0) {
    int frame = a.review().frame();
    if (ImGui::SliderInt("frame", &frame, 0, doc.frameCount() - 1)) a.review().setFrame(frame);
  }
  if (const auto& p = tools.proposal()) {
    ImGui::Separator();
    ImGui::Text("%s of %s", p->method.c_str(), tools.chosenObject().c_str());
    ImGui::Text("RMSE %.2f mm  inliers %.1f %%  overlap %.1f %%  %s", p->fit.quality.rmse_m * 1000,
                100 * p->fit.quality.inlier_fraction, 100 * p->fit.quality.overlap,
                p->fit.quality.passed ? "pass" : "FAIL");
    if (!p->note.empty()) ImGui::TextWrapped("%s", p->note.c_str());
    buttonRow({{"Accept (Enter)", [&] { tools.accept(); }},
               {"Retry (R)", [&] { tools.retry(); }},
               {"ICP (I)", [&] { tools.rerunIcp(); }}});
  }
  ImGui::Separator();
  ImGui::Text("Library (%zu meshes)", doc.library().size());
  ImGui::InputText("search", filter, filter_size);
  if (ImGui::BeginListBox("##library", ImVec2(-1, 150))) {
    for (const ObjectClass& o : doc.library().objects()) {
      if (filter[0] && o.name.find(filter) == std::string::npos) continue;
      if (ImGui::Selectable(o.name.c_str(), o.name == tools.chosenObject())) tools.chooseObject(o.name);
    }
    ImGui::EndListBox();
  }
  ImGui::Separator();
  ImGui::Text("Objects (%zu)", doc.objects().size());
  if (ImGui::BeginTable("objects", 4, ImGuiTableFlags_Borders | ImGuiTableFlags_ScrollY, ImVec2(-1, 180))) {
    for (const char* h : {"inst", "object", "class", "fit"}) ImGui::TableSetupColumn(h);
    ImGui::TableHeadersRow();
    for (const auto& o : doc.objects()) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      const std::string id = std::to_string(o.instance_id);
      const bool selected = o.instance_id == tools.selected();
      if (ImGui::Selectable(id.c_str(), selected, ImGuiSelectableFlags_SpanAllColumns))
        tools.selectInstance(o.instance_id);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(o.object.c_str());
      ImGui::TableNextColumn();
      ImGui::Text("%d", o.class_id);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(o.fit ? (o.fit->passed ? o.fit->method.c_str() : "FAIL") : "-");
    }
    ImGui::EndTable();
  }
  buttonRow({{"Delete (Del)", [&] { tools.deleteSelected(); }},
             {"Rename (N)", [&] { tools.renameSelected(); }},
             {"Undo (U)", [&] { tools.undo(); }}});
  ImGui::Separator();
  ImGui::TextUnformatted("Map colours (M):");
  for (ColorMode m : {ColorMode::Color, ColorMode::Normals, ColorMode::Confidence}) {
    ImGui::SameLine();
    ImGui::BeginDisabled(m == ColorMode::Confidence && !doc.hasConfidence());
    if (ImGui::RadioButton(colorModeName(m), views.colorMode() == m)) views.setColorMode(m);
    ImGui::EndDisabled();
  }
  if (views.colorMode() == ColorMode::Confidence) drawConfidenceLegend(a.options().stable_confidence);
  bool mesh_shown = views.sceneMeshShown();
  ImGui::BeginDisabled(!doc.sceneMesh());
  if (ImGui::Checkbox("Scene mesh instead of the map", &mesh_shown)) views.setSceneMeshShown(mesh_shown);
  ImGui::EndDisabled();
  ImGui::TextUnformatted("Help: H");
  ImGui::End();
  if (a.showHelp()) {
    // Over the map view, so the whole table fits at 1280x800.
    ImGui::SetNextWindowPos(ImVec2(20, 20));
    ImGui::SetNextWindowSize(ImVec2(std::min(600.0f, float(l.map.width + l.mesh.width) - 40), 0));
    ImGui::SetNextWindowBgAlpha(0.9f);
    ImGui::Begin("Shortcuts (H closes)", nullptr,
                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
    if (ImGui::BeginTable("help", 2, ImGuiTableFlags_SizingStretchProp)) {
      ImGui::TableSetupColumn("key", ImGuiTableColumnFlags_WidthFixed, 150.0f);
      ImGui::TableSetupColumn("action", ImGuiTableColumnFlags_WidthStretch);
      for (const auto& h : kHelp) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(h[0]);
        ImGui::TableNextColumn();
        ImGui::TextWrapped("%s", h[1]);
      }
      ImGui::EndTable();
    }
    ImGui::End();
  }
}


}  // namespace vklabel::gui
