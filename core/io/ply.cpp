#include "core/io/ply.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "core/io/files.h"
#include "core/io/text_parse.h"
#include "core/types/error.h"

namespace vklabel::io {

// binary_little_endian bodies are read and written in the host's byte order.
static_assert(std::endian::native == std::endian::little, "the PLY reader and writer assume a little-endian host");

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
  int scalar = -1;     // index into PlyData::scalars for other vertex properties
  double scale = 1.0;  // integer colours are scaled to [0, 1]
};

struct Element {
  std::string name;
  size_t count = 0;
  std::vector<Property> props;
};

// The fewest body bytes one row of e can take: binary rows hold every scalar and every list's
// count; an ascii row at least one character per property.
size_t minRowBytes(const Element& e, Format format) {
  if (format == Format::Ascii) return e.props.size();
  size_t bytes = 0;
  for (const Property& p : e.props) bytes += sizeOf(p.list ? p.count_type : p.type);
  return bytes;
}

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
    const auto* p = reinterpret_cast<const unsigned char*>(body_.data()) + pos_;
    pos_ += n;
    if (format_ == Format::BinaryLittle) return decode(t, p);
    std::array<unsigned char, 8> b{};
    std::reverse_copy(p, p + n, b.begin());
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
    while (pos_ < body_.size() && isSpace(body_[pos_])) line_ += body_[pos_++] == '\n';
    size_t end = pos_;
    while (end < body_.size() && !isSpace(body_[end])) ++end;
    if (end == pos_) fail("file ends early");
    const std::string_view tok = body_.substr(pos_, end - pos_);
    pos_ = end;
    double v;
    if (!parseNumber(tok, v)) fail("bad number '" + std::string(tok) + "'");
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


bool PlyData::hasVertexProperty(std::string_view name) const {
  return std::find(vertex_properties.begin(), vertex_properties.end(), name) != vertex_properties.end();
}

const PlyScalar* PlyData::scalar(std::string_view name) const {
  for (const PlyScalar& s : scalars)
    if (s.name == name) return &s;
  return nullptr;
}

PlyData readPly(const std::string& path) {
  const std::vector<uint8_t> bytes = readFileBytes(path);
  LineReader lines(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  std::string_view line;
  VKL_CHECK(lines.next(line) && trim(line) == "ply") << path << ": not a PLY file (no 'ply' on the first line)";
  PlyData ply;
  std::vector<Element> elements;
  Format format = Format::Ascii;
  bool has_format = false, has_end = false;
  constexpr size_t kNone = size_t(-1);
  size_t vertex_element = kNone;  // the first element called vertex: the one that is read
  while (!has_end && lines.next(line)) {
    auto bad = [&](const std::string& what) { VKL_FAIL() << path << ":" << lines.number() << ": " << what << ": '" << trim(line) << "'"; };
    std::string_view rest = line;
    const std::string_view key = nextToken(rest);
    if (key == "format") {
      const std::string_view f = nextToken(rest);
      if (f == "ascii") format = Format::Ascii;
      else if (f == "binary_little_endian") format = Format::BinaryLittle;
      else if (f == "binary_big_endian") format = Format::BinaryBig;
      else bad("unknown format");
      has_format = true;
    } else if (key == "element") {
      Element e;
      e.name = std::string(nextToken(rest));
      if (e.name.empty() || !parseNumber(nextToken(rest), e.count)) bad("expected 'element <name> <count>'");
      if (e.name == "vertex" && vertex_element == kNone) vertex_element = elements.size();
      elements.push_back(std::move(e));
    } else if (key == "property") {
      if (elements.empty()) bad("property before any element");
      Property p;
      std::string_view type = nextToken(rest);
      if (type == "list") {
        p.list = true;
        if (!parseType(nextToken(rest), p.count_type)) bad("unknown list count type");
        type = nextToken(rest);
      }
      if (!parseType(type, p.type)) bad("unknown property type");
      p.name = std::string(nextToken(rest));
      if (p.name.empty()) bad("property without a name");
      if (elements.size() - 1 == vertex_element && !p.list) {
        ply.vertex_properties.push_back(p.name);
        p.slot = slotOf(p.name);
        if (p.slot >= kRed && p.slot <= kBlue)
          p.scale = p.type == Type::U8 ? 1.0 / 255 : p.type == Type::U16 ? 1.0 / 65535 : 1.0;
        if (p.slot == kIgnored) {
          p.scalar = int(ply.scalars.size());
          ply.scalars.push_back(PlyScalar{.name = p.name});
        }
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

  VKL_CHECK(vertex_element != kNone) << path << ": no vertex element";
  const auto vertex_it = elements.begin() + std::ptrdiff_t(vertex_element);
  bool present[kSlots] = {};
  for (const Property& p : vertex_it->props)
    if (p.slot != kIgnored) present[p.slot] = true;
  VKL_CHECK(present[kX] && present[kY] && present[kZ]) << path << ": vertex element lacks x, y or z";
  const size_t n_vertices = vertex_it->count;
  const bool has_normals = present[kNx] || present[kNy] || present[kNz];
  const bool has_colors = present[kRed] || present[kGreen] || present[kBlue];
  const bool has_uvs = present[kU] || present[kV];

  BodyReader body(path, lines.rest(), format, lines.number() + 1);
  const size_t reserve = std::min(n_vertices, lines.rest().size());
  ply.positions.reserve(reserve);
  if (has_normals) ply.normals.reserve(reserve);
  if (has_colors) ply.colors.reserve(reserve);
  if (has_uvs) ply.uvs.reserve(reserve);
  for (PlyScalar& s : ply.scalars) s.values.reserve(reserve);
  // Each row takes at least minRowBytes of the body: a count the file cannot hold is refused
  // before the loop, which would otherwise spin through rows of nothing (an element with no
  // properties) or reserve memory the header asked for.
  size_t body_left = lines.rest().size();
  for (const Element& e : elements) {
    const size_t row_bytes = minRowBytes(e, format);
    if (e.count == 0) continue;
    if (row_bytes == 0)
      VKL_FAIL() << path << ": element '" << e.name << "' has " << e.count
                 << " rows but no properties; remove the element or give it properties";
    if (e.count > body_left / row_bytes)
      VKL_FAIL() << path << ": element '" << e.name << "' declares " << e.count << " rows, but the " << body_left
                 << " bytes after the header hold at most " << body_left / row_bytes
                 << "; the file is truncated or its header is wrong";
    body_left -= e.count * row_bytes;
  }
  for (const Element& e : elements) {
    const bool is_vertex = &e == &*vertex_it;
    const bool is_face = e.name == "face";
    for (size_t row = 0; row < e.count; ++row) {
      body.setRow(e, row);
      double v[kSlots] = {};
      for (const Property& p : e.props) {
        if (!p.list) {
          const double value = body.read(p.type);
          if (!is_vertex) continue;
          if (p.slot != kIgnored) v[p.slot] = value * p.scale;
          else ply.scalars[size_t(p.scalar)].values.push_back(float(value));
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
          if (i >= 2) ply.triangles.emplace_back(first, prev, int(index));
          prev = int(index);
        }
      }
      if (!is_vertex) continue;
      for (int slot = 0; slot < kSlots; ++slot)
        if (!std::isfinite(v[slot])) body.fail("a value that is not a finite number (NaN or infinity)");
      ply.positions.emplace_back(float(v[kX]), float(v[kY]), float(v[kZ]));
      if (has_normals) ply.normals.emplace_back(float(v[kNx]), float(v[kNy]), float(v[kNz]));
      if (has_colors) ply.colors.emplace_back(float(v[kRed]), float(v[kGreen]), float(v[kBlue]));
      if (has_uvs) ply.uvs.emplace_back(float(v[kU]), float(v[kV]));
    }
  }
  return ply;
}

void writePly(const std::string& path, const PlyData& data, const PlyWriteOptions& options) {
  const size_t n = data.positions.size();
  const auto check = [&](size_t size, const char* what) {
    VKL_CHECK(size == 0 || size == n) << path << ": " << size << " " << what << " for " << n << " vertices";
  };
  check(data.normals.size(), "normals");
  check(data.colors.size(), "colours");
  check(data.uvs.size(), "texture coordinates");
  for (const PlyScalar& s : data.scalars) check(s.values.size(), s.name.c_str());

  std::string header = "ply\nformat binary_little_endian 1.0\ncomment " + options.comment + "\nelement vertex " +
                       std::to_string(n) + "\nproperty float x\nproperty float y\nproperty float z\n";
  size_t stride = 12;
  if (!data.normals.empty()) header += "property float nx\nproperty float ny\nproperty float nz\n", stride += 12;
  if (!data.colors.empty()) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n", stride += 3;
  if (!data.uvs.empty()) header += "property float texture_u\nproperty float texture_v\n", stride += 8;
  for (const PlyScalar& s : data.scalars) header += "property float " + s.name + "\n", stride += 4;
  if (options.face_element)
    header += "element face " + std::to_string(data.triangles.size()) + "\nproperty list uchar int vertex_indices\n";
  header += "end_header\n";

  std::vector<uint8_t> out(header.size() + n * stride + (options.face_element ? data.triangles.size() * 13 : 0));
  std::memcpy(out.data(), header.data(), header.size());
  uint8_t* p = out.data() + header.size();
  const auto put = [&p](const void* src, size_t bytes) {
    std::memcpy(p, src, bytes);
    p += bytes;
  };
  for (size_t i = 0; i < n; ++i) {
    put(data.positions[i].data(), 12);
    if (!data.normals.empty()) put(data.normals[i].data(), 12);
    if (!data.colors.empty())
      for (int k = 0; k < 3; ++k) *p++ = uint8_t(std::lround(std::clamp(data.colors[i][k], 0.0f, 1.0f) * 255.0f));
    if (!data.uvs.empty()) put(data.uvs[i].data(), 8);
    for (const PlyScalar& s : data.scalars) put(&s.values[i], 4);
  }
  if (options.face_element)
    for (const Eigen::Vector3i& t : data.triangles) {
      *p++ = 3;
      for (int k = 0; k < 3; ++k) {
        const int32_t index = t[k];
        put(&index, 4);
      }
    }
  writeFileAtomic(path, out.data(), out.size());
}

}  // namespace vklabel::io
