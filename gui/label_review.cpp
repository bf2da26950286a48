#include "gui/label_review.h"

#include <algorithm>

#include "core/export/label_colors.h"
#include "core/types/error.h"

namespace vklabel::gui {

LabelReview::LabelReview(const gpu::Context& ctx, Document& document) : ctx_(ctx), document_(document) {}

LabelReview::~LabelReview() = default;

void LabelReview::setFrame(int frame) {
  if (!document_.trajectory()) return;
  frame_ = std::clamp(frame, 0, document_.frameCount() - 1);
}

void LabelReview::render() {
  const scene::Scene& scene = document_.scene();
  const Trajectory& trajectory = *document_.trajectory();
  if (!log_) {
    io::LogOptions lo;
    if (!scene.files.camera.empty()) lo.camera_file = scene.path(scene.files.camera);
    log_ = io::openLog(scene.path(scene.files.log), lo);
    VKL_CHECK(log_->size() == trajectory.size())
        << scene.files.trajectory << " has " << trajectory.size() << " poses for " << log_->size()
        << " log frames; label review needs one pose per frame";
    labels_ = std::make_unique<render::LabelRenderer>(
        ctx_, render::LabelRendererConfig{.intrinsics = log_->camera().intrinsics});
    label_mesh_ids_.clear();
  }
  const Frame frame = log_->read(size_t(frame_));
  std::vector<render::RenderItem> items;
  for (const auto& o : document_.objects()) {
    auto it = label_mesh_ids_.find(o.object);
    if (it == label_mesh_ids_.end())
      it = label_mesh_ids_.emplace(o.object, labels_->addMesh(*document_.mesh(o.object))).first;
    items.push_back({it->second, o.T_world_object, uint16_t(o.class_id),
                     uint16_t(o.instance_id)});
  }
  const LabelFrame lf =
      labels_->renderOne(trajectory.poses[size_t(frame_)].T_world_camera, items, &frame.depth, false);
  const ImageRgb8 overlay = exporters::colorLabels(lf.instance_ids, frame.color.empty() ? nullptr : &frame.color);
  if (!image_ || int(image_->width()) != overlay.width || int(image_->height()) != overlay.height)
    image_ = std::make_unique<gpu::Image2D>(ctx_, uint32_t(overlay.width), uint32_t(overlay.height),
                                            VK_FORMAT_R8G8B8A8_UNORM);
  std::vector<uint8_t> rgba(overlay.pixels() * 4, 255);
  for (size_t i = 0; i < overlay.pixels(); ++i)
    for (int c = 0; c < 3; ++c) rgba[i * 4 + c] = overlay.data[i * 3 + c];
  image_->upload(rgba.data(), rgba.size());
}

}  // namespace vklabel::gui
