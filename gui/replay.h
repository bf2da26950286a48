#pragma once
// Replay files of vklabel-annotate (docs/gui.md): one input event a line, applied one per
// rendered frame. How the GUI is tested under Xvfb, and how a user files a reproducible bug.
//
//   size W H                  window size (first line only; default 1280 800)
//   click X Y                 left click at window pixel (X, Y)
//   press X Y, move X Y, release X Y   left button down, moved, up (drags the gizmo)
//   drag X0 Y0 X1 Y1 [BUTTON] drag with right (orbit, default) or middle (pan)
//   scroll X Y STEPS          mouse wheel at (X, Y); positive zooms in
//   key NAME                  a shortcut key (T, 1, 3, Enter, R, U, Delete, ...)
//   colors MODE               map colours: rgb, normals or confidence (the panel's buttons)
//   scene-mesh on|off         the scene mesh instead of the map (the panel's checkbox)
//   object NAME               choose a library object (the library list)
//   select ID                 select a placed instance (the object list)
//   frame N                   label review frame (the slider)
//   camera frame N            map camera = the camera of log frame N
//   wait N                    render N frames without input
//   screenshot NAME           write NAME.png (the whole window) to the screenshot folder
//   quit                      stop (also at the end of the file)
// '#' starts a comment.
#include <string>
#include <vector>

namespace vklabel::gui {

struct ReplayEvent {
  std::string kind;               // the first word
  std::vector<double> numbers;    // numeric arguments
  std::string text;               // key / object / screenshot name, drag button
  int line = 0;                   // in the file, for messages
  std::string source;             // the line as written, without its comment, for the windows' logs
};

struct ReplayScript {
  int width = 1280, height = 800;
  std::vector<ReplayEvent> events;
};

// Throws vklabel::Error naming file:line and what is wrong.
ReplayScript readReplay(const std::string& path);

class Annotator;

// Applies one event of a script from readReplay to the annotator. `wait` and `screenshot` are the
// window's to carry out: they set *wait_frames (frames to render without input) and *screenshot
// (the PNG's name). Returns false for `quit`.
bool applyReplayEvent(Annotator& annotator, const ReplayEvent& event, int* wait_frames, std::string* screenshot);

}  // namespace vklabel::gui
