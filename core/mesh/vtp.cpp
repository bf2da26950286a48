// VTK XML PolyData (.vtp), the mesh format of LabelFusion's object_data.yaml. Reads every Piece's
// Points, Polys (polygons as fans) and Strips, and the point data's normals, colours and texture
// coordinates, in every DataArray encoding VTK writes: ascii, inline binary (base64) and appended
// (base64 or raw), each uncompressed or zlib-compressed, with UInt32 or UInt64 block headers and
// either byte order. File format: https://docs.vtk.org/en/latest/design_documents/VTKFileFormats.html
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "core/io/files.h"
#include "core/mesh/detail/helpers.h"
#include "core/types/error.h"

namespace vklabel::mesh::detail {
namespace {

struct XmlElement {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;  // character data (or, for AppendedData, the bytes after '_')
  std::vector<XmlElement> children;
  size_t offset = 0;  // in the file, for line numbers

  const std::string* attribute(const std::string& key) const {
    const auto it = attributes.find(key);
    return it == attributes.end() ? nullptr : &it->second;
  }
  const XmlElement* child(const std::string& child_name) const {
    for (const XmlElement& c : children)
      if (c.name == child_name) return &c;
    return nullptr;
  }
};

// Just enough XML for VTK files: elements, attributes, text, comments and declarations; no
// entities beyond the five predefined ones (VTK writes none in the parts read here).
class XmlParser {
 public:
  XmlParser(const std::string& path, const std::string& text) : path_(path), s_(text) {}

  XmlElement parseDocument() {
    skipSpaceAndMisc();
    VKL_CHECK(pos_ < s_.size() && s_[pos_] == '<') << path_ << ": no XML element (is this a VTK XML .vtp file?)";
    return parseElement();
  }

  std::string where(size_t offset) const {
    return path_ + ":" + std::to_string(1 + std::count(s_.begin(), s_.begin() + std::ptrdiff_t(offset), '\n'));
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { VKL_FAIL() << where(pos_) << ": " << what; }

  void skipSpace() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  void skipPast(const char* end) {
    const size_t e = s_.find(end, pos_);
    if (e == std::string::npos) fail(std::string("unterminated markup, no '") + end + "'");
    pos_ = e + std::strlen(end);
  }
  void skipSpaceAndMisc() {
    for (;;) {
      skipSpace();
      if (s_.compare(pos_, 4, "<!--") == 0) skipPast("-->");
      else if (s_.compare(pos_, 2, "<?") == 0) skipPast("?>");
      else if (s_.compare(pos_, 2, "<!") == 0) skipPast(">");
      else return;
    }
  }
  std::string name() {
    const size_t b = pos_;
    while (pos_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[pos_])) || std::strchr("_:-.", s_[pos_])))
      ++pos_;
    if (b == pos_) fail("expected a name");
    return s_.substr(b, pos_ - b);
  }
  static std::string unescape(std::string v) {
    static const std::pair<const char*, char> kEntities[] = {
        {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}, {"&amp;", '&'}};
    for (const auto& [entity, c] : kEntities)
      for (size_t p; (p = v.find(entity)) != std::string::npos;) v.replace(p, std::strlen(entity), 1, c);
    return v;
  }

  XmlElement parseElement() {
    XmlElement e;
    e.offset = pos_;
    ++pos_;  // '<'
    e.name = name();
    for (;;) {
      skipSpace();
      if (pos_ >= s_.size()) fail("file ends inside <" + e.name + ">");
      if (s_.compare(pos_, 2, "/>") == 0) {
        pos_ += 2;
        return e;
      }
      if (s_[pos_] == '>') break;
      const std::string key = name();
      skipSpace();
      if (pos_ >= s_.size() || s_[pos_] != '=') fail("expected '=' after attribute '" + key + "'");
      ++pos_;
      skipSpace();
      const char quote = pos_ < s_.size() ? s_[pos_] : 0;
      if (quote != '"' && quote != '\'') fail("attribute '" + key + "' has no quoted value");
      const size_t end = s_.find(quote, pos_ + 1);
      if (end == std::string::npos) fail("unterminated value of attribute '" + key + "'");
      e.attributes[key] = unescape(s_.substr(pos_ + 1, end - pos_ - 1));
      pos_ = end + 1;
    }
    ++pos_;  // '>'
    if (e.name == "AppendedData") {
      // Raw appended bytes may contain anything, '<' included: they run from '_' to the last tag.
      const size_t underscore = s_.find('_', pos_);
      const size_t close = s_.rfind("</AppendedData>");
      if (underscore == std::string::npos || close == std::string::npos || close < underscore)
        fail("<AppendedData> without '_' and </AppendedData>");
      e.text = s_.substr(underscore + 1, close - underscore - 1);
      pos_ = close + std::strlen("</AppendedData>");
      return e;
    }
    for (;;) {
      const size_t lt = s_.find('<', pos_);
      if (lt == std::string::npos) fail("file ends inside <" + e.name + ">");
      e.text.append(s_, pos_, lt - pos_);
      pos_ = lt;
      if (s_.compare(pos_, 4, "<!--") == 0) {
        skipPast("-->");
      } else if (s_.compare(pos_, 2, "</") == 0) {
        pos_ += 2;
        const std::string closing = name();
        if (closing != e.name) fail("</" + closing + "> closes <" + e.name + ">");
        skipPast(">");
        return e;
      } else {
        e.children.push_back(parseElement());
      }
    }
  }

  const std::string& path_;
  const std::string& s_;
  size_t pos_ = 0;
};

// Base64 that also accepts several padded encodings back to back: VTK encodes a compressed
// array's header and its blocks separately.
std::vector<uint8_t> decodeBase64(std::string_view text, const std::string& where) {
  std::vector<uint8_t> out;
  out.reserve(text.size() / 4 * 3);
  uint32_t acc = 0;
  int bits = 0;
  for (const char c : text) {
    int v;
    if (c >= 'A' && c <= 'Z') v = c - 'A';
    else if (c >= 'a' && c <= 'z') v = c - 'a' + 26;
    else if (c >= '0' && c <= '9') v = c - '0' + 52;
    else if (c == '+') v = 62;
    else if (c == '/') v = 63;
    else if (c == '=') { acc = 0, bits = 0; continue; }  // end of one encoding: drop the partial byte
    else if (std::isspace(static_cast<unsigned char>(c))) continue;
    else VKL_FAIL() << where << ": character '" << c << "' in base64 data";
    acc = (acc << 6) | uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(uint8_t(acc >> bits));
      acc &= (1u << bits) - 1;
    }
  }
  return out;
}

// How the binary arrays of a file are laid out (VTKFile attributes).
struct BinaryLayout {
  bool big_endian = false;
  size_t header_bytes = 4;  // UInt32 or UInt64
  bool zlib = false;
};

uint64_t readUnsigned(const uint8_t* p, size_t bytes, bool big_endian) {
  uint64_t v = 0;
  for (size_t i = 0; i < bytes; ++i) v |= uint64_t(p[big_endian ? bytes - 1 - i : i]) << (8 * i);
  return v;
}

// One binary array: a header (byte count, or block table when compressed), then the data.
std::vector<uint8_t> unpackBlocks(const std::vector<uint8_t>& in, size_t begin, const BinaryLayout& L,
                                  const std::string& where) {
  const size_t H = L.header_bytes;
  const auto header = [&](size_t i) {
    VKL_CHECK(begin + (i + 1) * H <= in.size()) << where << ": binary data ends inside its header";
    return readUnsigned(in.data() + begin + i * H, H, L.big_endian);
  };
  if (!L.zlib) {
    const uint64_t n = header(0);
    VKL_CHECK(begin + H + n <= in.size()) << where << ": binary data ends early (header says " << n << " bytes)";
    return {in.begin() + std::ptrdiff_t(begin + H), in.begin() + std::ptrdiff_t(begin + H + n)};
  }
  const uint64_t blocks = header(0), block_size = header(1), last_size = header(2);
  std::vector<uint8_t> out;
  size_t at = begin + (3 + blocks) * H;
  for (uint64_t b = 0; b < blocks; ++b) {
    const uint64_t compressed = header(3 + b);
    const uint64_t expected = b + 1 == blocks && last_size != 0 ? last_size : block_size;
    VKL_CHECK(at + compressed <= in.size()) << where << ": compressed block " << b << " ends early";
    const size_t old = out.size();
    out.resize(old + expected);
    uLongf got = uLongf(expected);
    VKL_CHECK(uncompress(out.data() + old, &got, in.data() + at, uLong(compressed)) == Z_OK && got == expected)
        << where << ": zlib block " << b << " does not decompress to " << expected << " bytes";
    at += compressed;
  }
  return out;
}

struct ArrayReader {
  const XmlParser& xml;
  BinaryLayout layout;
  const XmlElement* appended = nullptr;
  std::vector<uint8_t> appended_bytes;  // AppendedData, decoded once

  // The array's values as doubles (indices and coordinates both fit exactly), row-major.
  std::vector<double> read(const XmlElement& a, int* components = nullptr) {
    const std::string where = xml.where(a.offset) + ": DataArray '" +
                              (a.attribute("Name") ? *a.attribute("Name") : std::string()) + "'";
    const std::string type = a.attribute("type") ? *a.attribute("type") : "";
    const std::string format = a.attribute("format") ? *a.attribute("format") : "ascii";
    if (components) *components = a.attribute("NumberOfComponents") ? std::atoi(a.attribute("NumberOfComponents")->c_str()) : 1;
    std::vector<double> values;
    if (format == "ascii") {
      const char* p = a.text.c_str();
      for (char* end;; p = end) {
        const double v = std::strtod(p, &end);
        if (end == p) break;
        values.push_back(v);
      }
      while (*p && std::isspace(static_cast<unsigned char>(*p))) ++p;
      VKL_CHECK(*p == 0) << where << ": '" << std::string(p, std::min<size_t>(std::strlen(p), 20)) << "' is not a number";
      return values;
    }
    std::vector<uint8_t> bytes;
    if (format == "binary") {
      bytes = unpackBlocks(decodeBase64(a.text, where), 0, layout, where);
    } else if (format == "appended") {
      VKL_CHECK(appended) << where << ": format 'appended' but the file has no <AppendedData>";
      const size_t offset = a.attribute("offset") ? std::strtoull(a.attribute("offset")->c_str(), nullptr, 10) : 0;
      const std::string* enc = appended->attribute("encoding");
      if (enc && *enc == "raw") {
        if (appended_bytes.empty()) appended_bytes.assign(appended->text.begin(), appended->text.end());
        bytes = unpackBlocks(appended_bytes, offset, layout, where);
      } else {
        VKL_CHECK(offset <= appended->text.size()) << where << ": offset " << offset << " past the appended data";
        bytes = unpackBlocks(decodeBase64(std::string_view(appended->text).substr(offset), where), 0, layout, where);
      }
    } else {
      VKL_FAIL() << where << ": unknown format '" << format << "' (expected ascii, binary or appended)";
    }
    return convert(bytes, type, where);
  }

  std::vector<double> convert(const std::vector<uint8_t>& bytes, const std::string& type, const std::string& where) {
    static const std::map<std::string, std::pair<size_t, char>> kTypes = {
        {"Int8", {1, 'i'}},    {"UInt8", {1, 'u'}},   {"Int16", {2, 'i'}},   {"UInt16", {2, 'u'}},
        {"Int32", {4, 'i'}},   {"UInt32", {4, 'u'}},  {"Int64", {8, 'i'}},   {"UInt64", {8, 'u'}},
        {"Float32", {4, 'f'}}, {"Float64", {8, 'f'}}};
    const auto it = kTypes.find(type);
    VKL_CHECK(it != kTypes.end()) << where << ": unknown type '" << type << "'";
    const auto [size, kind] = it->second;
    VKL_CHECK(bytes.size() % size == 0) << where << ": " << bytes.size() << " bytes is not a whole number of " << type;
    std::vector<double> values(bytes.size() / size);
    for (size_t i = 0; i < values.size(); ++i) {
      const uint64_t u = readUnsigned(bytes.data() + i * size, size, layout.big_endian);
      if (kind == 'u') values[i] = double(u);
      else if (kind == 'i') values[i] = double(int64_t(u << (64 - 8 * size)) >> (64 - 8 * size));
      else if (size == 4) values[i] = std::bit_cast<float>(uint32_t(u));
      else values[i] = std::bit_cast<double>(u);
    }
    return values;
  }
};

}  // namespace

Mesh parseVtp(const std::string& path) {
  const std::string text = io::readTextFile(path);
  XmlParser xml(path, text);
  const XmlElement root = xml.parseDocument();
  const std::string at_root = xml.where(root.offset);
  VKL_CHECK(root.name == "VTKFile" && root.attribute("type") && *root.attribute("type") == "PolyData")
      << at_root << ": not a VTK XML PolyData file (expected <VTKFile type=\"PolyData\">)";
  ArrayReader reader{xml, {}, root.child("AppendedData"), {}};
  if (const std::string* o = root.attribute("byte_order")) reader.layout.big_endian = *o == "BigEndian";
  if (const std::string* h = root.attribute("header_type")) {
    VKL_CHECK(*h == "UInt32" || *h == "UInt64") << at_root << ": header_type '" << *h << "' (expected UInt32 or UInt64)";
    reader.layout.header_bytes = *h == "UInt64" ? 8 : 4;
  }
  if (const std::string* c = root.attribute("compressor"); c && !c->empty()) {
    VKL_CHECK(*c == "vtkZLibDataCompressor")
        << at_root << ": compressor '" << *c << "' is not supported (only vtkZLibDataCompressor); "
        << "save the file again with zlib compression or none";
    reader.layout.zlib = true;
  }
  const XmlElement* poly = root.child("PolyData");
  VKL_CHECK(poly) << at_root << ": no <PolyData>";

  Mesh mesh;
  for (const XmlElement& piece : poly->children) {
    if (piece.name != "Piece") continue;
    const std::string where = xml.where(piece.offset) + ": Piece";
    const int base = int(mesh.positions.size());
    const XmlElement* points = piece.child("Points");
    VKL_CHECK(points && points->child("DataArray")) << where << ": no <Points> array";
    int comps = 0;
    const std::vector<double> xyz = reader.read(*points->child("DataArray"), &comps);
    VKL_CHECK(comps == 3 && xyz.size() % 3 == 0) << where << ": Points need 3 components, got " << comps;
    const size_t n = xyz.size() / 3;
    for (size_t i = 0; i < n; ++i) mesh.positions.emplace_back(float(xyz[3 * i]), float(xyz[3 * i + 1]), float(xyz[3 * i + 2]));

    // Point data: VTK names its active arrays in attributes of <PointData>; else common names.
    if (const XmlElement* pd = piece.child("PointData")) {
      const auto find = [&](const char* attribute, std::initializer_list<const char*> names) -> const XmlElement* {
        for (const XmlElement& a : pd->children) {
          const std::string* name = a.attribute("Name");
          if (a.name != "DataArray" || !name) continue;
          if (const std::string* active = pd->attribute(attribute); active && *active == *name) return &a;
          for (const char* candidate : names)
            if (*name == candidate) return &a;
        }
        return nullptr;
      };
      const auto take = [&](const XmlElement* a, int want_min, int want_max, auto store) {
        if (!a) return;
        int c = 0;
        const std::vector<double> v = reader.read(*a, &c);
        VKL_CHECK(c >= want_min && c <= want_max && v.size() == n * size_t(c))
            << xml.where(a->offset) << ": point array '" << *a->attribute("Name") << "' has " << c
            << " components and " << v.size() << " values for " << n << " points";
        const std::string* type = a->attribute("type");
        for (size_t i = 0; i < n; ++i) store(&v[i * size_t(c)], type ? *type : std::string());
      };
      take(find("Normals", {"Normals", "normals"}), 3, 3, [&](const double* v, const std::string&) {
        mesh.normals.emplace_back(float(v[0]), float(v[1]), float(v[2]));
      });
      take(find("Scalars", {"RGB", "RGBA", "rgb", "Colors", "colors"}), 3, 4, [&](const double* v, const std::string& type) {
        const float k = type == "UInt8" ? 1.0f / 255.0f : type == "UInt16" ? 1.0f / 65535.0f : 1.0f;
        mesh.colors.emplace_back(float(v[0]) * k, float(v[1]) * k, float(v[2]) * k);
      });
      take(find("TCoords", {"TCoords", "Texture Coordinates", "tcoords"}), 2, 2,
           [&](const double* v, const std::string&) { mesh.uvs.emplace_back(float(v[0]), float(v[1])); });
    }
    // Cells: connectivity and end offsets (VTK 9 may write a leading 0).
    const auto cells = [&](const char* element, auto emit) {
      const XmlElement* e = piece.child(element);
      if (!e) return;
      const XmlElement *conn = nullptr, *offs = nullptr;
      for (const XmlElement& a : e->children) {
        if (const std::string* name = a.attribute("Name")) {
          if (*name == "connectivity") conn = &a;
          if (*name == "offsets") offs = &a;
        }
      }
      VKL_CHECK(conn && offs) << xml.where(e->offset) << ": <" << element << "> needs 'connectivity' and 'offsets' arrays";
      const std::vector<double> c = reader.read(*conn);
      std::vector<double> o = reader.read(*offs);
      if (!o.empty() && o.front() == 0) o.erase(o.begin());
      size_t begin = 0;
      for (size_t k = 0; k < o.size(); ++k) {
        const size_t end = size_t(o[k]);
        VKL_CHECK(end >= begin && end <= c.size())
            << xml.where(offs->offset) << ": " << element << " cell " << k << " ends at " << end << " of " << c.size();
        std::vector<int> ids;
        for (size_t i = begin; i < end; ++i) {
          VKL_CHECK(c[i] >= 0 && size_t(c[i]) < n)
              << xml.where(conn->offset) << ": " << element << " cell " << k << ": point " << c[i] << " out of range (" << n << " points)";
          ids.push_back(base + int(c[i]));
        }
        emit(ids);
        begin = end;
      }
    };
    cells("Polys", [&](const std::vector<int>& ids) {
      for (size_t i = 1; i + 1 < ids.size(); ++i) mesh.triangles.emplace_back(ids[0], ids[i], ids[i + 1]);
    });
    cells("Strips", [&](const std::vector<int>& ids) {
      // Every other triangle of a strip is wound the other way round.
      for (size_t i = 0; i + 2 < ids.size(); ++i)
        mesh.triangles.push_back(i % 2 == 0 ? Eigen::Vector3i(ids[i], ids[i + 1], ids[i + 2])
                                            : Eigen::Vector3i(ids[i + 1], ids[i], ids[i + 2]));
    });
  }
  // Point data present in only some pieces cannot be kept per vertex.
  const size_t n = mesh.positions.size();
  if (mesh.normals.size() != n) mesh.normals.clear();
  if (mesh.colors.size() != n) mesh.colors.clear();
  if (mesh.uvs.size() != n) mesh.uvs.clear();
  return mesh;
}

}  // namespace vklabel::mesh::detail
