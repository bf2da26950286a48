#pragma once
// The label review: the camera image of one log frame with the labels that the label rasteriser
// (render::LabelRenderer, as `vklabel render` uses it) draws for the placed objects, blended as
// exporters::colorLabels does. The log and the renderer are opened on first use.
#include <map>
#include <memory>
#include <string>

#include "core/gpu/context.h"
#include "core/gpu/image.h"
#include "core/io/frame_source.h"
#include "core/render/label_renderer.h"
#include "gui/document.h"

namespace vklabel::gui {

class LabelReview {
 public:
  LabelReview(const gpu::Context& ctx, Document& document);
  ~LabelReview();

  int frame() const { return frame_; }
  void setFrame(int frame);  // clamped to the log; ignored without a trajectory

  void render();  // of the current frame, into image()
  const gpu::Image2D* image() const { return image_.get(); }  // RGBA8; none before the first render

 private:
  const gpu::Context& ctx_;
  Document& document_;
  int frame_ = 0;
  std::unique_ptr<io::FrameSource> log_;
  std::unique_ptr<render::LabelRenderer> labels_;
  std::map<std::string, uint32_t> label_mesh_ids_;  // by object name, in labels_
  std::unique_ptr<gpu::Image2D> image_;
};

}  // namespace vklabel::gui
