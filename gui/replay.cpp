#include "gui/replay.h"

#include <fstream>
#include <sstream>

#include "core/types/error.h"
#include "gui/annotator.h"
#include "gui/view_renderer.h"

namespace vklabel::gui {

ReplayScript readReplay(const std::string& path) {
  std::ifstream in(path);
  VKL_CHECK(in) << path << ": cannot open the replay file";
  ReplayScript script;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    line = line.substr(0, line.find('#'));
    std::istringstream ls(line);
    ReplayEvent e;
    e.line = n;
    if (!(ls >> e.kind)) continue;
    e.source = line.substr(line.find_first_not_of(" \t"));
    e.source.erase(e.source.find_last_not_of(" \t\r") + 1);
    const std::string where = path + ":" + std::to_string(n) + ": ";
    const auto numbers = [&](size_t count) {
      for (size_t i = 0; i < count; ++i) {
        double v;
        VKL_CHECK(ls >> v) << where << "'" << e.kind << "' takes " << count << " numbers";
        e.numbers.push_back(v);
      }
    };
    const auto word = [&] { VKL_CHECK(ls >> e.text) << where << "'" << e.kind << "' needs a name"; };
    if (e.kind == "size") {
      VKL_CHECK(script.events.empty()) << where << "'size' must come before every event";
      numbers(2);
      VKL_CHECK(e.numbers[0] >= 320 && e.numbers[1] >= 240) << where << "window smaller than 320x240";
      script.width = int(e.numbers[0]), script.height = int(e.numbers[1]);
      continue;
    } else if (e.kind == "click" || e.kind == "press" || e.kind == "move" || e.kind == "release") {
      numbers(2);
    } else if (e.kind == "drag") {
      numbers(4);
      if (!(ls >> e.text)) e.text = "right";
      VKL_CHECK(e.text == "right" || e.text == "middle") << where << "drag button is 'right' or 'middle'";
    } else if (e.kind == "scroll") {
      numbers(3);
    } else if (e.kind == "key" || e.kind == "object" || e.kind == "screenshot") {
      word();
    } else if (e.kind == "colors") {
      word();
      VKL_CHECK(colorModeByName(e.text)) << where << "colors are 'rgb', 'normals' or 'confidence'";
    } else if (e.kind == "scene-mesh") {
      word();
      VKL_CHECK(e.text == "on" || e.text == "off") << where << "expected 'scene-mesh on' or 'scene-mesh off'";
    } else if (e.kind == "select" || e.kind == "frame" || e.kind == "wait") {
      numbers(1);
    } else if (e.kind == "camera") {
      std::string what;
      VKL_CHECK((ls >> what) && what == "frame") << where << "expected 'camera frame N'";
      numbers(1);
    } else if (e.kind != "quit") {
      VKL_FAIL() << where << "unknown event '" << e.kind << "' (see docs/gui.md)";
    }
    std::string rest;
    VKL_CHECK(!(ls >> rest)) << where << "unexpected '" << rest << "'";
    script.events.push_back(std::move(e));
  }
  return script;
}

bool applyReplayEvent(Annotator& a, const ReplayEvent& e, int* wait_frames, std::string* screenshot) {
  const auto& n = e.numbers;
  if (e.kind == "click") a.click(n[0], n[1]);
  else if (e.kind == "press") a.mouseDown(n[0], n[1]);
  else if (e.kind == "move") a.mouseMove(n[0], n[1]);
  else if (e.kind == "release") a.mouseUp(n[0], n[1]);
  else if (e.kind == "drag") {
    const int steps = 10;
    for (int i = 0; i < steps; ++i)
      a.drag((n[2] - n[0]) / steps, (n[3] - n[1]) / steps, e.text == "middle" ? 2 : 1,
             n[0] + (n[2] - n[0]) * i / steps, n[1] + (n[3] - n[1]) * i / steps);
  } else if (e.kind == "scroll") a.scroll(n[0], n[1], n[2]);
  else if (e.kind == "key") a.key(e.text);
  else if (e.kind == "colors") a.views().setColorMode(*colorModeByName(e.text));  // checked by readReplay
  else if (e.kind == "scene-mesh") a.views().setSceneMeshShown(e.text == "on");
  else if (e.kind == "object") a.tools().chooseObject(e.text);
  else if (e.kind == "select") a.tools().selectInstance(int(n[0]));
  else if (e.kind == "frame") a.review().setFrame(int(n[0]));
  else if (e.kind == "camera") a.views().setMapCameraToFrame(int(n[0]));
  else if (e.kind == "wait") *wait_frames = int(n[0]);
  else if (e.kind == "screenshot") *screenshot = e.text;
  else if (e.kind == "quit") return false;
  return true;
}

}  // namespace vklabel::gui
