#include "core/export/exporter.h"

#include <algorithm>
#include <charconv>

#include "core/export/output.h"
#include "core/io/image_io.h"
#include "core/types/error.h"

namespace vklabel::exporters {

const char* formatName(Format f) {
  switch (f) {
    case Format::LabelFusion: return "labelfusion";
    case Format::Bop: return "bop";
    case Format::Coco: return "coco";
  }
  return "?";
}

std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

const std::vector<uint8_t>& ColorPng::bytes() const {
  // A PNG log's own file: its bytes decode to exactly this image, so it is copied, not encoded.
  if (frame_->color_stored.codec == StoredImage::Codec::Png) return frame_->color_stored.bytes;
  std::call_once(once_, [this] {
    const StageTimer timer(nullptr, ExportTimes::kColorPng);
    bytes_ = io::encodePngRgb8(frame_->color);
  });
  return bytes_;
}

std::vector<Format> allFormats() { return {Format::LabelFusion, Format::Bop, Format::Coco}; }

std::vector<Format> parseFormats(const std::string& list) {
  std::vector<Format> out;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t end = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, end - start);
    const auto all = allFormats();
    const auto it = std::find_if(all.begin(), all.end(), [&](Format f) { return name == formatName(f); });
    VKL_CHECK(it != all.end()) << "--format: unknown format '" << name << "' (known: labelfusion, bop, coco)";
    VKL_CHECK(std::find(out.begin(), out.end(), *it) == out.end()) << "--format: '" << name << "' given twice";
    out.push_back(*it);
    start = end + 1;
  }
  return out;
}

std::vector<std::unique_ptr<Exporter>> makeExporters(const ExportScene& scene) {
  VKL_CHECK(!scene.formats.empty()) << "no export format chosen";
  std::vector<std::unique_ptr<Exporter>> out;
  for (Format f : scene.formats) {
    if (f == Format::LabelFusion) out.push_back(detail::makeLabelFusion(scene));
    if (f == Format::Bop) out.push_back(detail::makeBop(scene));
  }
  if (std::find(scene.formats.begin(), scene.formats.end(), Format::Coco) != scene.formats.end()) {
    const Exporter* images = nullptr;  // BOP's rgb/ is preferred: COCO files usually sit beside BOP scenes
    for (const auto& e : out)
      if (!images || e->format() == Format::Bop) images = e.get();
    out.push_back(detail::makeCoco(scene, images));
  }
  return out;
}

}  // namespace vklabel::exporters
