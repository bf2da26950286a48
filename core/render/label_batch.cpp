// Reading a label batch back: the id and depth images of a frame, and per object its BOP
// statistics, boxes and masks from the readback memory.
#include <algorithm>

#include "core/render/detail/label_renderer_impl.h"
#include "core/render/layout.h"

namespace vklabel::render {

namespace {

void unpackMask(const uint32_t* words, int w, int h, ImageGray8& out) {
  out = ImageGray8(w, h, 0);
  const uint32_t wpr = detail::wordsPerRow(uint32_t(w));
  for (int v = 0; v < h; ++v)
    for (uint32_t k = 0; k < wpr; ++k) {
      uint32_t bits = words[size_t(v) * wpr + k];
      while (bits) {
        const int b = __builtin_ctz(bits);
        bits &= bits - 1;
        out.at(int(k * 32 + b), v) = 1;
      }
    }
}

std::array<int, 4> toBox(const uint32_t* box, int offset_x, int offset_y) {
  if (box[0] == 0xffffffffu) return {-1, -1, -1, -1};
  return {int(box[0]) - offset_x, int(box[1]) - offset_y, int(box[2]) - int(box[0]), int(box[3]) - int(box[1])};
}

}  // namespace

size_t LabelBatch::first() const { return slot_.first; }
uint32_t LabelBatch::size() const { return slot_.frames; }

LabelView LabelBatch::view(uint32_t f) const {
  const detail::LabelSlot& s = slot_;
  VKL_CHECK(f < s.frames) << "label batch: frame " << f << " of " << s.frames;
  const size_t npix = size_t(s.image_w) * s.image_h;
  const int w = int(s.image_w), h = int(s.image_h);
  if (s.keys) return {w, h, reinterpret_cast<const uint64_t*>(s.labels.hostView().data()) + f * npix};
  return {w, h, s.labels.hostView().data() + f * npix, s.has_depth ? s.depth.hostView().data() + f * npix : nullptr};
}

uint32_t LabelBatch::maskWordsPerRow() const { return detail::wordsPerRow(slot_.image_w); }

const uint32_t* LabelBatch::maskWords(uint32_t f) const {
  const detail::LabelSlot& s = slot_;
  VKL_CHECK(f < s.frames) << "label batch: frame " << f << " of " << s.frames;
  if (!s.full || !s.with_masks) return nullptr;
  const size_t mask_words = size_t(maskWordsPerRow()) * s.image_h;
  return s.masks.hostView().data() + size_t(f) * s.items.size() * 2 * mask_words;
}

LabelFrame LabelBatch::frame(uint32_t f, bool mask_images) const {
  const detail::LabelSlot& s = slot_;
  const LabelView v = view(f);
  const size_t npix = size_t(v.width) * v.height;
  LabelFrame lf;
  lf.class_ids = ImageU16(v.width, v.height);
  lf.instance_ids = ImageU16(v.width, v.height);
  for (size_t i = 0; i < npix; ++i) {
    const uint32_t id = v.id(i);
    lf.class_ids.data[i] = LabelView::classId(id);
    lf.instance_ids.data[i] = LabelView::instanceId(id);
  }
  if (v.hasDepth()) {
    lf.depth = ImageF32(v.width, v.height);
    for (size_t i = 0; i < npix; ++i) lf.depth.data[i] = v.depth(i);
  }
  if (!s.full) return lf;
  const size_t nobj = s.items.size();
  const size_t mask_words = size_t(detail::wordsPerRow(s.image_w)) * s.image_h;
  for (size_t k = 0; k < nobj; ++k) {
    const size_t slot = f * nobj + k;
    const uint32_t* st = s.stats.hostView().data() + slot * VKL_LABEL_STATS;
    ObjectLabel o;
    o.class_id = s.items[k].class_id;
    o.instance_id = s.items[k].instance_id;
    o.T_camera_object = s.T_co[slot];
    o.px_count_image = st[VKL_LABEL_STAT_COUNT_IMAGE];
    o.px_count_all = s.enlarged_canvas ? st[VKL_LABEL_STAT_COUNT_ALL] : o.px_count_image;
    o.px_count_valid = st[VKL_LABEL_STAT_COUNT_VALID];
    o.px_count_visib = st[VKL_LABEL_STAT_COUNT_VISIB];
    o.visib_fract = o.px_count_all ? double(o.px_count_visib) / o.px_count_all : 0.0;
    o.bbox_obj = toBox(st + VKL_LABEL_STAT_OBJ_BOX, int(s.margin_x), int(s.margin_y));
    o.bbox_visib = toBox(st + VKL_LABEL_STAT_VIS_BOX, 0, 0);
    if (s.with_masks && mask_images) {
      const uint32_t* words = s.masks.hostView().data() + slot * 2 * mask_words;
      unpackMask(words, v.width, v.height, o.mask);
      unpackMask(words + mask_words, v.width, v.height, o.mask_visib);
    }
    lf.objects.push_back(std::move(o));
  }
  return lf;
}

}  // namespace vklabel::render
