// Stanford PLY: ascii, binary_little_endian and binary_big_endian. Vertex x y z with optional
// normals, colours and UVs; face index lists become triangle fans; other elements are skipped.
#include <algorithm>
#include <array>

#include "core/io/files.h"
#include "core/io/text_parse.h"
#include "core/mesh/mesh_detail.h"
#include "core/types/error.h"

namespace vklabel::mesh::detail {
namespace {

enum class Type { I8, U8, I16, U16, I32, U32, F32, F64 };
enum class Format { Ascii, BinaryLittle, BinaryBig };

bool parseType(std::string_view name, Type& t) {
  static constexpr std::pair<std::string_view, Type> kNames[] = {
      {"char", Type::I8},    {"int8", Type::I8},     {"uchar", Type::U8},   {"uint8", Type::U8},
      {"short", Type::I16},  {"int16", Type::I16},   {"ushort", Type::U16}, {"uint16", Type::U16},
      {"int", Type::I32},    {"int32", Type::I32},   {"uint", Type::U32},   {"uint32", Type::U32},
      {"float", Type::F32},  {"float32", Type::F32}, {"double", Type::F64}, {"float64", Type::F64}};
  for (const auto& [n, type] : kNames)
    if (n == name) return t = type, true;
  return false;
}

size_t sizeOf(Type t) {
  switch (t) {
    case Type::I8: case Type::U8: return 1;
    case Type::I16: case Type::U16: return 2;
    case Type::I32: case Type::U32: case Type::F32: return 4;
    case Type::F64: return 8;
  }
  return 0;
}

// Where a vertex property goes: position, normal, colour and UV components.
enum Slot { kX, kY, kZ, kNx, kNy, kNz, kRed, kGreen, kBlue, kU, kV, kSlots, kIgnored = -1 };

int slotOf(std::string_view name) {
  static constexpr std::pair<std::string_view, int> kNames[] = {
      {"x", kX}, {"y", kY}, {"z", kZ}, {"nx", kNx}, {"ny", kNy}, {"nz", kNz},
      {"red", kRed}, {"green", kGreen}, {"blue", kBlue},
      {"diffuse_red", kRed}, {"diffuse_green", kGreen}, {"diffuse_blue", kBlue},
      {"s", kU}, {"t", kV}, {"u", kU}, {"v", kV},
      {"texture_u", kU}, {"texture_v", kV}, {"texture_s", kU}, {"texture_t", kV}};
  for (const auto& [n, slot] : kNames)
    if (n == name) return slot;
  return kIgnored;
}

struct Property {
  std::string name;
  Type type = Type::F32;
  bool list = false;
  Type count_type = Type::U8;
  int slot = kIgnored;
  double scale = 1.0;  // integer colours are scaled to [0, 1]
};

struct Element {
  std::string name;
  size_t count = 0;
  std::vector<Property> props;
};

// Reads the values of the body one at a time, in any of the three encodings. Errors name the
// file, the element row and (ascii) the line.
class BodyReader {
 public:
  BodyReader(const std::string& path, std::string_view body, Format format, int line)
      : path_(path), body_(body), format_(format), line_(line) {}

  void setRow(const Element& e, size_t row) { element_ = &e, row_ = row; }

  double read(Type t) {
    if (format_ == Format::Ascii) return readAscii();
    const size_t n = sizeOf(t);
    if (body_.size() - pos_ < n) fail("file ends early");
    std::array<unsigned char, 8> b{};
    std::memcpy(b.data(), body_.data() + pos_, n);
    pos_ += n;
    if (format_ == Format::BinaryBig) std::reverse(b.begin(), b.begin() + n);  // files -> host (LE)
    return decode(t, b.data());
  }

  // An integer value (list counts, indices); non-integers and negatives are errors.
  size_t readIndex(Type t, const char* what) {
    const double d = read(t);
    if (!(d >= 0 && d == std::floor(d) && d < 4294967296.0)) fail(std::string("bad ") + what + " " + std::to_string(d));
    return size_t(d);
  }

  [[noreturn]] void fail(const std::string& what) const {
    ErrorBuilder b;
    b << path_;
    if (format_ == Format::Ascii) b << ":" << line_;
    b << ": " << (element_ ? element_->name : "") << " " << row_ << ": " << what;
    b.raise();
  }

 private:
  static double decode(Type t, const unsigned char* p) {
    auto as = [p]<typename T>(T) {
      T v;
      std::memcpy(&v, p, sizeof v);
      return double(v);
    };
    switch (t) {
      case Type::I8: return as(int8_t{});
      case Type::U8: return as(uint8_t{});
      case Type::I16: return as(int16_t{});
      case Type::U16: return as(uint16_t{});
      case Type::I32: return as(int32_t{});
      case Type::U32: return as(uint32_t{});
      case Type::F32: return as(float{});
      case Type::F64: return as(double{});
    }
    return 0;
  }

  double readAscii() {
    while (pos_ < body_.size() && io::isSpace(body_[pos_])) line_ += body_[pos_++] == '\n';
    size_t end = pos_;
    while (end < body_.size() && !io::isSpace(body_[end])) ++end;
    if (end == pos_) fail("file ends early");
    const std::string_view tok = body_.substr(pos_, end - pos_);
    pos_ = end;
    double v;
    if (!io::parseNumber(tok, v)) fail("bad number '" + std::string(tok) + "'");
    return v;
  }

  const std::string& path_;
  std::string_view body_;
  Format format_;
  int line_;
  size_t pos_ = 0;
  const Element* element_ = nullptr;
  size_t row_ = 0;
};

}  // namespace

Mesh parsePly(const std::string& path) {
  const std::string text = io::readTextFile(path);
  io::LineReader lines(text);
  std::string_view line;
  VKL_CHECK(lines.next(line) && io::trim(line) == "ply") << path << ": not a PLY file (no 'ply' on the first line)";
  std::vector<Element> elements;
  Format format = Format::Ascii;
  bool has_format = false, has_end = false;
  while (!has_end && lines.next(line)) {
    auto bad = [&](const std::string& what) { VKL_FAIL() << path << ":" << lines.number() << ": " << what << ": '" << io::trim(line) << "'"; };
    std::string_view rest = line;
    const std::string_view key = io::nextToken(rest);
    if (key == "format") {
      const std::string_view f = io::nextToken(rest);
      if (f == "ascii") format = Format::Ascii;
      else if (f == "binary_little_endian") format = Format::BinaryLittle;
      else if (f == "binary_big_endian") format = Format::BinaryBig;
      else bad("unknown format");
      has_format = true;
    } else if (key == "element") {
      Element e;
      e.name = std::string(io::nextToken(rest));
      if (e.name.empty() || !io::parseNumber(io::nextToken(rest), e.count)) bad("expected 'element <name> <count>'");
      elements.push_back(std::move(e));
    } else if (key == "property") {
      if (elements.empty()) bad("property before any element");
      Property p;
      std::string_view type = io::nextToken(rest);
      if (type == "list") {
        p.list = true;
        if (!parseType(io::nextToken(rest), p.count_type)) bad("unknown list count type");
        type = io::nextToken(rest);
      }
      if (!parseType(type, p.type)) bad("unknown property type");
      p.name = std::string(io::nextToken(rest));
      if (p.name.empty()) bad("property without a name");
      if (elements.back().name == "vertex" && !p.list) {
        p.slot = slotOf(p.name);
        if (p.slot >= kRed && p.slot <= kBlue)
          p.scale = p.type == Type::U8 ? 1.0 / 255 : p.type == Type::U16 ? 1.0 / 65535 : 1.0;
      }
      elements.back().props.push_back(std::move(p));
    } else if (key == "end_header") {
      has_end = true;
    } else if (key != "comment" && key != "obj_info" && !key.empty()) {
      bad("unknown header line");
    }
  }
  VKL_CHECK(has_end) << path << ": PLY header has no end_header";
  VKL_CHECK(has_format) << path << ": PLY header has no format line";

  const auto vertex_it = std::find_if(elements.begin(), elements.end(), [](const Element& e) { return e.name == "vertex"; });
  VKL_CHECK(vertex_it != elements.end()) << path << ": no vertex element";
  bool present[kSlots] = {};
  for (const Property& p : vertex_it->props)
    if (p.slot != kIgnored) present[p.slot] = true;
  VKL_CHECK(present[kX] && present[kY] && present[kZ]) << path << ": vertex element lacks x, y or z";
  const size_t n_vertices = vertex_it->count;

  Mesh mesh;
  BodyReader body(path, lines.rest(), format, lines.number() + 1);
  const size_t reserve = std::min(n_vertices, lines.rest().size());
  mesh.positions.reserve(reserve);
  for (const Element& e : elements) {
    const bool is_vertex = &e == &*vertex_it;
    const bool is_face = e.name == "face";
    for (size_t row = 0; row < e.count; ++row) {
      body.setRow(e, row);
      double v[kSlots] = {};
      for (const Property& p : e.props) {
        if (!p.list) {
          const double value = body.read(p.type);
          if (is_vertex && p.slot != kIgnored) v[p.slot] = value * p.scale;
          continue;
        }
        const size_t n = body.readIndex(p.count_type, "list length");
        const bool indices = is_face && (p.name == "vertex_indices" || p.name == "vertex_index");
        if (indices && n < 3) body.fail("a face needs at least 3 vertices, has " + std::to_string(n));
        int first = 0, prev = 0;
        for (size_t i = 0; i < n; ++i) {
          if (!indices) {
            body.read(p.type);
            continue;
          }
          const size_t index = body.readIndex(p.type, "vertex index");
          if (index >= n_vertices)
            body.fail("vertex index " + std::to_string(index) + " out of range (" + std::to_string(n_vertices) + " vertices)");
          if (i == 0) first = int(index);
          if (i >= 2) mesh.triangles.emplace_back(first, prev, int(index));
          prev = int(index);
        }
      }
      if (!is_vertex) continue;
      mesh.positions.emplace_back(float(v[kX]), float(v[kY]), float(v[kZ]));
      if (present[kNx] || present[kNy] || present[kNz]) mesh.normals.emplace_back(float(v[kNx]), float(v[kNy]), float(v[kNz]));
      if (present[kRed] || present[kGreen] || present[kBlue]) mesh.colors.emplace_back(float(v[kRed]), float(v[kGreen]), float(v[kBlue]));
      if (present[kU] || present[kV]) mesh.uvs.emplace_back(float(v[kU]), float(v[kV]));
    }
  }
  return mesh;
}

}  // namespace vklabel::mesh::detail
