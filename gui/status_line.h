#pragma once
// The panel's status line: what the last action did or why it did nothing. Each new line is also
// printed to stderr, so a replay's log tells the session's story.
#include <cstdio>
#include <string>

namespace vklabel::gui {

class StatusLine {
 public:
  void set(const std::string& text) {
    text_ = text;
    std::fprintf(stderr, "vklabel-annotate: %s\n", text.c_str());
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

}  // namespace vklabel::gui
