// COCO instance segmentation (cocodataset.org/#format-data), built the way bop_toolkit's
// scripts/calc_gt_coco.py converts a BOP scene:
//   segmentation  uncompressed RLE {"counts", "size": [h, w]} of the visible mask
//   bbox          [x, y, w, h] of the amodal mask inside the image, w = max_x - min_x + 1
//                 (pycoco_utils.bbox_from_binary_mask; BOP's own bbox_obj has no + 1)
//   area          visible pixel count;  iscrowd 0;  ignore = visib_fract < 0.1
// Objects with an empty visible or amodal mask get no annotation. Image ids are log frame
// indices; annotation ids count from 1 in image order.
#include <algorithm>
#include <array>
#include <filesystem>
#include <optional>

#include "core/export/output.h"
#include "core/types/error.h"

namespace vklabel::exporters {

namespace {

// [x0, y0, x1, y1] of the set pixels, inclusive; nullopt when none. From the rows' words: a row
// with no bit set costs its words' OR.
std::optional<std::array<int, 4>> setPixelBox(const BitMask& m) {
  int x0 = m.width, y0 = m.height, x1 = -1, y1 = -1;
  for (int v = 0; v < m.height; ++v) {
    const uint32_t* words = m.row(v);
    for (uint32_t k = 0; k < m.words_per_row; ++k) {
      if (!words[k]) continue;
      const int first = int(k * 32) + __builtin_ctz(words[k]);
      x0 = std::min(x0, first);
      y0 = std::min(y0, v), y1 = v;
      break;
    }
    if (y1 != v) continue;
    for (uint32_t k = m.words_per_row; k-- > 0;)
      if (words[k]) {
        x1 = std::max(x1, int(k * 32) + 31 - __builtin_clz(words[k]));
        break;
      }
  }
  if (x1 < 0) return std::nullopt;
  return std::array<int, 4>{x0, y0, x1, y1};
}

}  // namespace

std::vector<uint32_t> cocoRle(const BitMask& mask) {
  const int w = mask.width, h = mask.height;
  if (w <= 0 || h <= 0) return {};
  const auto box = setPixelBox(mask);
  if (!box) return {uint32_t(w) * uint32_t(h)};
  const auto [x0, y0, x1, y1] = *box;
  // Column-major runs, starting with zeros; only the box is read, the pixels around it are zeros.
  std::vector<uint32_t> counts;
  bool current = false;
  uint32_t run = uint32_t(x0) * uint32_t(h) + uint32_t(y0);
  for (int u = x0; u <= x1; ++u) {
    for (int v = y0; v <= y1; ++v) {
      const bool set = mask.at(u, v);
      if (set != current) {
        counts.push_back(run);
        current = set;
        run = 0;
      }
      ++run;
    }
    // Zeros below the box, then above it in the next column or, after the last, the columns right of it.
    const uint32_t zeros = uint32_t(h - 1 - y1) + (u < x1 ? uint32_t(y0) : uint32_t(w - 1 - x1) * uint32_t(h));
    if (zeros && current) {
      counts.push_back(run);
      current = false;
      run = 0;
    }
    run += zeros;
  }
  counts.push_back(run);
  return counts;
}

namespace detail {

namespace {

namespace fs = std::filesystem;

constexpr double kIgnoreBelowVisibFract = 0.1;  // calc_gt_coco.py: "objects smaller than 10% visible"

// [x, y, w, h] of the set pixels with inclusive width; nullopt when none.
std::optional<std::array<int, 4>> inclusiveBox(const BitMask& m) {
  const auto b = setPixelBox(m);
  if (!b) return std::nullopt;
  return std::array<int, 4>{(*b)[0], (*b)[1], (*b)[2] - (*b)[0] + 1, (*b)[3] - (*b)[1] + 1};
}

class CocoExporter : public Exporter {
 public:
  CocoExporter(const ExportScene& s, const Exporter* images)
      : scene_(s), dir_((fs::path(s.out_dir) / "coco").string()), images_(images), records_(dir_) {}

  Format format() const override { return Format::Coco; }
  bool needsMasks() const override { return true; }

  void begin() override {
    prepareFormatDir(dir_, scene_.fingerprint);
    if (!images_) fs::create_directories(fs::path(dir_) / "images");
  }

  std::vector<std::string> frameFiles(int index) const override {
    std::vector<std::string> files = {records_.path(index)};
    if (!images_) files.push_back(colorImagePath(index));
    return files;
  }

  std::string colorImagePath(int index) const override {
    if (images_) return images_->colorImagePath(index);
    return (fs::path(dir_) / "images" / (padded(index, 6) + ".png")).string();
  }

  void writeFrame(const ExportFrame& f, util::ThreadPool& jobs) override {
    jobs.submit([this, f] {
      const StageTimer timer(scene_.times, ExportTimes::kRecords);
      const LabelFrame& L = *f.labels;
      if (!images_) writeColorPng(colorImagePath(f.index), f);
      const int w = L.class_ids.width, h = L.class_ids.height;
      Json image = {{"id", f.index},
                    {"file_name", fs::path(colorImagePath(f.index)).lexically_relative(dir_).string()},
                    {"width", w},
                    {"height", h}};
      Json annotations = Json::array();
      for (size_t k = 0; k < L.objects.size(); ++k) {
        const ObjectLabel& o = L.objects[k];
        std::optional<std::array<int, 4>> bbox;
        std::vector<uint32_t> counts;
        {
          const StageTimer coco(nullptr, ExportTimes::kCoco);
          bbox = inclusiveBox(f.masks->amodal(k));
          if (o.px_count_visib > 0 && bbox) counts = cocoRle(f.masks->visible(k));
        }
        if (o.px_count_visib == 0 || !bbox) continue;
        annotations.push_back({{"image_id", f.index},
                               {"category_id", int(o.class_id)},
                               {"iscrowd", 0},
                               {"area", o.px_count_visib},
                               {"bbox", Json::array({(*bbox)[0], (*bbox)[1], (*bbox)[2], (*bbox)[3]})},
                               {"segmentation", {{"counts", std::move(counts)}, {"size", Json::array({h, w})}}},
                               {"width", w},
                               {"height", h},
                               {"ignore", o.visib_fract < kIgnoreBelowVisibFract}});
      }
      records_.write(f.index, {{"image", image}, {"annotations", annotations}});
    });
  }

  void finish() override {
    Json categories = Json::array(), images = Json::array(), annotations = Json::array();
    for (const ExportClass& c : scene_.classes)
      categories.push_back({{"id", c.id}, {"name", c.name}, {"supercategory", c.class_name}});
    int next_id = 1;
    for (auto& [index, r] : records_.readAll()) {
      images.push_back(r.at("image"));
      for (Json& a : r.at("annotations")) {
        Json entry = {{"id", next_id++}};
        entry.update(a);
        annotations.push_back(std::move(entry));
      }
    }
    const Json out = {{"info", {{"description", "vklabel render"}, {"version", "1.0"}}},
                      {"licenses", Json::array()},
                      {"categories", categories},
                      {"images", images},
                      {"annotations", annotations}};
    writeJson((fs::path(dir_) / "instances.json").string(), out, 2);
  }

 private:
  ExportScene scene_;
  std::string dir_;
  const Exporter* images_;
  FrameRecords records_;
};

}  // namespace

std::unique_ptr<Exporter> makeCoco(const ExportScene& scene, const Exporter* images) {
  return std::make_unique<CocoExporter>(scene, images);
}

}  // namespace detail
}  // namespace vklabel::exporters
