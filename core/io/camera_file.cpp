#include "core/io/camera_file.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "core/io/files.h"
#include "core/io/yaml_file.h"
#include "core/io/text_parse.h"
#include "core/types/error.h"

namespace vklabel::io {
namespace {

// A top-level value of a YAML or JSON camera file, before it is given a meaning.
struct Value {
  std::optional<double> number;   // set when the value is a number
  std::optional<std::string> text;  // set when the value is a scalar (numbers too, as written)
  std::optional<std::vector<double>> list;  // set when the value is a list of numbers
};
using Fields = std::map<std::string, Value>;

Fields fieldsFromYaml(const std::string& path, const std::string& text) {
  const YAML::Node root = parseYaml(path, text);
  VKL_CHECK(root.IsMap()) << path << ": expected a YAML mapping of camera keys";
  Fields fields;
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& node = kv.second;
    Value v;
    if (node.IsScalar()) {
      v.text = node.Scalar();
      v.number = parseDouble(*v.text);
    } else if (node.IsSequence()) {
      std::vector<double> list;
      for (const auto& item : node) {
        const auto d = item.IsScalar() ? parseDouble(item.Scalar()) : std::nullopt;
        VKL_CHECK(d) << path << ": key '" << key << "': expected a list of numbers";
        list.push_back(*d);
      }
      v.list = std::move(list);
    }
    fields[key] = std::move(v);
  }
  return fields;
}

Fields fieldsFromJson(const std::string& path, const std::string& text) {
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    VKL_FAIL() << path << ": JSON syntax error: " << e.what();
  }
  VKL_CHECK(root.is_object()) << path << ": expected a JSON object of camera keys";
  Fields fields;
  for (const auto& [key, node] : root.items()) {
    Value v;
    if (node.is_number()) {
      v.number = node.get<double>();
      v.text = node.dump();
    } else if (node.is_string()) {
      v.text = node.get<std::string>();
    } else if (node.is_boolean()) {
      v.text = node.get<bool>() ? "true" : "false";
    } else if (node.is_array()) {
      std::vector<double> list;
      for (const auto& item : node) {
        VKL_CHECK(item.is_number()) << path << ": key '" << key << "': expected a list of numbers";
        list.push_back(item.get<double>());
      }
      v.list = std::move(list);
    }
    fields[key] = std::move(v);
  }
  return fields;
}

class FieldReader {
 public:
  FieldReader(const std::string& path, Fields fields) : path_(path), fields_(std::move(fields)) {}

  bool has(const std::string& key) const { return fields_.count(key) != 0; }

  std::optional<double> number(const std::string& key) const {
    auto it = fields_.find(key);
    if (it == fields_.end()) return std::nullopt;
    VKL_CHECK(it->second.number && std::isfinite(*it->second.number))
        << path_ << ": key '" << key << "': expected a number, got '"
        << it->second.text.value_or("(not a scalar)") << "'";
    return it->second.number;
  }
  double required(const std::string& key) const {
    auto v = number(key);
    VKL_CHECK(v) << path_ << ": missing key '" << key << "'";
    return *v;
  }
  std::optional<int> positiveInt(const std::string& key) const {
    auto v = number(key);
    if (!v) return std::nullopt;
    VKL_CHECK(*v >= 1 && *v <= 1e6 && std::floor(*v) == *v)
        << path_ << ": key '" << key << "': expected a positive whole number, got " << *v;
    return int(*v);
  }
  std::optional<std::string> text(const std::string& key) const {
    auto it = fields_.find(key);
    if (it == fields_.end()) return std::nullopt;
    VKL_CHECK(it->second.text) << path_ << ": key '" << key << "': expected a string";
    return it->second.text;
  }
  std::optional<bool> boolean(const std::string& key) const {
    const std::optional<std::string> t = text(key);
    if (!t) return std::nullopt;
    VKL_CHECK(*t == "true" || *t == "false")
        << path_ << ": key '" << key << "': expected true or false, got '" << *t << "'";
    return *t == "true";
  }
  const std::vector<double>* list(const std::string& key) const {
    auto it = fields_.find(key);
    if (it == fields_.end()) return nullptr;
    VKL_CHECK(it->second.list) << path_ << ": key '" << key << "': expected a list of numbers";
    return &*it->second.list;
  }
  void rejectUnknown(const std::vector<std::string>& known) const {
    for (const auto& [key, v] : fields_) {
      bool ok = false;
      for (const auto& k : known) ok = ok || k == key;
      VKL_CHECK(ok) << path_ << ": unknown key '" << key << "' (see docs/formats.md)";
    }
  }

 private:
  std::string path_;
  Fields fields_;
};

void checkPositive(const std::string& path, const char* key, double v) {
  VKL_CHECK(v > 0) << path << ": key '" << key << "': must be positive, got " << v;
}

CameraFile cameraFromFields(const std::string& path, const FieldReader& f) {
  f.rejectUnknown({"width", "height", "fx", "fy", "cx", "cy", "intrinsic_matrix",
                   "depth_units_per_metre", "depth_scale", "fps", "klg_jpeg_channels", "color_registered"});
  CameraFile cam;
  cam.width = f.positiveInt("width");
  cam.height = f.positiveInt("height");
  VKL_CHECK(cam.width) << path << ": missing key 'width'";
  VKL_CHECK(cam.height) << path << ": missing key 'height'";
  if (const std::vector<double>* m = f.list("intrinsic_matrix")) {
    // Open3D PinholeCameraIntrinsic: K stored column-major, K(r, c) = m[3c + r].
    VKL_CHECK(!f.has("fx") && !f.has("fy") && !f.has("cx") && !f.has("cy"))
        << path << ": give either 'intrinsic_matrix' or fx/fy/cx/cy, not both";
    VKL_CHECK(m->size() == 9) << path << ": key 'intrinsic_matrix': expected 9 values, got "
                              << m->size();
    const auto& k = *m;
    VKL_CHECK(k[1] == 0 && k[2] == 0 && k[3] == 0 && k[5] == 0 && k[8] == 1)
        << path << ": key 'intrinsic_matrix': not a pinhole K without skew (column-major)";
    cam.fx = k[0];
    cam.fy = k[4];
    cam.cx = k[6];
    cam.cy = k[7];
  } else {
    cam.fx = f.required("fx");
    cam.fy = f.required("fy");
    cam.cx = f.required("cx");
    cam.cy = f.required("cy");
  }
  checkPositive(path, "fx", cam.fx);
  checkPositive(path, "fy", cam.fy);
  VKL_CHECK(!(f.has("depth_units_per_metre") && f.has("depth_scale")))
      << path << ": give either 'depth_units_per_metre' or its alias 'depth_scale', not both";
  const char* scale_key = f.has("depth_scale") ? "depth_scale" : "depth_units_per_metre";
  cam.depth_units_per_metre = f.number(scale_key);
  if (cam.depth_units_per_metre) {
    // 0.001 is the usual "metres per unit" of other tools: refuse it rather than read x1000 depth.
    VKL_CHECK(*cam.depth_units_per_metre >= 1)
        << path << ": key '" << scale_key << "': " << *cam.depth_units_per_metre
        << " is below 1; vklabel wants stored units per metre (1000 for millimetres)";
  }
  cam.fps = f.number("fps");
  if (cam.fps) checkPositive(path, "fps", *cam.fps);
  cam.klg_jpeg_channels = f.text("klg_jpeg_channels");
  VKL_CHECK(!cam.klg_jpeg_channels || *cam.klg_jpeg_channels == "bgr" ||
            *cam.klg_jpeg_channels == "rgb")
      << path << ": key 'klg_jpeg_channels': expected 'bgr' or 'rgb', got '"
      << *cam.klg_jpeg_channels << "'";
  cam.color_registered = f.boolean("color_registered");
  return cam;
}

// 7-Scenes camera-intrinsics.txt: nine numbers, a row-major 3x3 K.
CameraFile cameraFromKText(const std::string& path, const std::string& text) {
  std::vector<double> k;
  std::istringstream lines(text);
  std::string line;
  for (int lineno = 1; std::getline(lines, line); ++lineno) {
    for (const std::string& tok : splitWhitespace(stripComment(line))) {
      const auto d = parseDouble(tok);
      VKL_CHECK(d && std::isfinite(*d))
          << path << ":" << lineno << ": not a number: '" << tok << "'";
      k.push_back(*d);
    }
  }
  VKL_CHECK(k.size() == 9) << path << ": expected 9 numbers (a 3x3 K matrix), got " << k.size();
  VKL_CHECK(k[1] == 0 && k[3] == 0 && k[6] == 0 && k[7] == 0 && k[8] == 1)
      << path << ": not a pinhole K matrix without skew (expected [fx 0 cx; 0 fy cy; 0 0 1])";
  CameraFile cam;
  cam.fx = k[0];
  cam.fy = k[4];
  cam.cx = k[2];
  cam.cy = k[5];
  checkPositive(path, "fx", cam.fx);
  checkPositive(path, "fy", cam.fy);
  return cam;
}

std::string formatNumber(double v) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);  // shortest text that reads back exactly
  return std::string(buf, res.ptr);
}

}  // namespace

CameraFile CameraFile::fromModel(const CameraModel& camera) {
  CameraFile f;
  f.width = camera.intrinsics.width;
  f.height = camera.intrinsics.height;
  f.fx = camera.intrinsics.fx;
  f.fy = camera.intrinsics.fy;
  f.cx = camera.intrinsics.cx;
  f.cy = camera.intrinsics.cy;
  f.depth_units_per_metre = camera.depth_units_per_metre;
  f.fps = camera.fps;
  f.color_registered = camera.color_registered;
  return f;
}

CameraModel CameraFile::toModel(const CameraModel& defaults) const {
  CameraModel m = defaults;
  m.intrinsics.width = width.value_or(defaults.intrinsics.width);
  m.intrinsics.height = height.value_or(defaults.intrinsics.height);
  m.intrinsics.fx = fx;
  m.intrinsics.fy = fy;
  m.intrinsics.cx = cx;
  m.intrinsics.cy = cy;
  m.depth_units_per_metre = depth_units_per_metre.value_or(defaults.depth_units_per_metre);
  m.fps = fps.value_or(defaults.fps);
  m.color_registered = color_registered.value_or(defaults.color_registered);
  return m;
}

CameraFile readCameraFile(const std::string& path) {
  const std::vector<uint8_t> bytes = readFileBytes(path);
  const std::string text(bytes.begin(), bytes.end());
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".yaml" || ext == ".yml")
    return cameraFromFields(path, {path, fieldsFromYaml(path, text)});
  if (ext == ".json") return cameraFromFields(path, {path, fieldsFromJson(path, text)});
  if (ext == ".txt") return cameraFromKText(path, text);
  VKL_FAIL() << path << ": unknown camera file type '" << ext
             << "' (expected .yaml, .yml, .json, or a 7-Scenes .txt K matrix)";
}

void writeCameraFile(const std::string& path, const CameraFile& c) {
  std::ostringstream os;
  os << "# vklabel camera file: pinhole intrinsics in pixels (pixel centres at integers),\n"
     << "# depth_units_per_metre = stored depth value per metre. See docs/formats.md.\n";
  if (c.width) os << "width: " << *c.width << "\n";
  if (c.height) os << "height: " << *c.height << "\n";
  os << "fx: " << formatNumber(c.fx) << "\n"
     << "fy: " << formatNumber(c.fy) << "\n"
     << "cx: " << formatNumber(c.cx) << "\n"
     << "cy: " << formatNumber(c.cy) << "\n";
  if (c.depth_units_per_metre)
    os << "depth_units_per_metre: " << formatNumber(*c.depth_units_per_metre) << "\n";
  if (c.fps) os << "fps: " << formatNumber(*c.fps) << "\n";
  if (c.klg_jpeg_channels) os << "klg_jpeg_channels: " << *c.klg_jpeg_channels << "\n";
  if (c.color_registered) os << "color_registered: " << (*c.color_registered ? "true" : "false") << "\n";
  const std::string text = os.str();
  writeFileAtomic(path, text.data(), text.size());
}

}  // namespace vklabel::io
