// The .vtp reader (VTK XML PolyData) on files written here in every encoding VTK uses, on a
// round trip of a real YCB mesh, and on bad files.
#include <gtest/gtest.h>
#include <zlib.h>

#include <bit>
#include <cstring>
#include <fstream>

#include "core/mesh/geometry.h"
#include "core/mesh/mesh_io.h"
#include "core/types/error.h"
#include "tests/mesh/mesh_test_util.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;

std::string base64(const std::vector<uint8_t>& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < in.size(); i += 3) {
    const uint32_t n = uint32_t(in[i]) << 16 | (i + 1 < in.size() ? uint32_t(in[i + 1]) << 8 : 0) |
                       (i + 2 < in.size() ? in[i + 2] : 0);
    out += k[n >> 18 & 63];
    out += k[n >> 12 & 63];
    out += i + 1 < in.size() ? k[n >> 6 & 63] : '=';
    out += i + 2 < in.size() ? k[n & 63] : '=';
  }
  return out;
}

// How a test file stores its arrays: the encodings VTK's writer offers.
struct Encoding {
  std::string format = "ascii";  // ascii | binary | appended
  bool raw = false;              // appended: raw bytes instead of base64
  bool zlib = false;
  bool header64 = false;         // UInt64 headers instead of UInt32
  bool big_endian = false;
  size_t block_size = 64;        // small, so arrays span several compressed blocks
};

// Writes Float32 points, Int32/Int64 cells and optional point data as VTK does.
class VtpWriter {
 public:
  explicit VtpWriter(Encoding e) : e_(std::move(e)) {}

  template <typename T>
  std::string array(const std::string& type, const std::string& name, int components, const std::vector<T>& v) {
    std::string head = "<DataArray type=\"" + type + "\" Name=\"" + name + "\" NumberOfComponents=\"" +
                       std::to_string(components) + "\" format=\"" + e_.format + "\"";
    if (e_.format == "ascii") {
      std::string text;
      for (const T& x : v) text += std::to_string(x) + " ";
      return head + ">\n" + text + "\n</DataArray>\n";
    }
    std::vector<uint8_t> data;
    for (const T& x : v) put(data, x);
    const std::string block = encode(data);
    if (e_.format == "binary") return head + ">" + block + "</DataArray>\n";
    head += " offset=\"" + std::to_string(appended_.size()) + "\"/>\n";
    appended_ += block;
    return head;
  }

  std::string file(const std::string& piece) const {
    std::string s = "<?xml version=\"1.0\"?>\n<!-- written by the vklabel tests -->\n"
                    "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"" +
                    std::string(e_.big_endian ? "BigEndian" : "LittleEndian") + "\" header_type=\"" +
                    (e_.header64 ? "UInt64" : "UInt32") + "\"" +
                    (e_.zlib ? " compressor=\"vtkZLibDataCompressor\"" : "") + ">\n<PolyData>\n" + piece +
                    "</PolyData>\n";
    if (e_.format == "appended")
      s += "<AppendedData encoding=\"" + std::string(e_.raw ? "raw" : "base64") + "\">\n_" + appended_ +
           "\n</AppendedData>\n";
    return s + "</VTKFile>\n";
  }

 private:
  template <typename T>
  void put(std::vector<uint8_t>& out, T x) const {
    uint8_t b[sizeof(T)];
    std::memcpy(b, &x, sizeof(T));
    if (e_.big_endian) std::reverse(b, b + sizeof(T));
    out.insert(out.end(), b, b + sizeof(T));
  }
  void putHeader(std::vector<uint8_t>& out, uint64_t v) const {
    if (e_.header64) put(out, v);
    else put(out, uint32_t(v));
  }
  std::string bytes(const std::vector<uint8_t>& b) const {
    return e_.raw ? std::string(b.begin(), b.end()) : base64(b);
  }
  // VTK: uncompressed, header and data in one encoding; compressed, the block table and the
  // blocks each encoded on their own.
  std::string encode(const std::vector<uint8_t>& data) const {
    std::vector<uint8_t> header;
    if (!e_.zlib) {
      putHeader(header, data.size());
      header.insert(header.end(), data.begin(), data.end());
      return bytes(header);
    }
    std::vector<std::vector<uint8_t>> blocks;
    for (size_t at = 0; at < data.size(); at += e_.block_size) {
      const size_t n = std::min(e_.block_size, data.size() - at);
      uLongf size = compressBound(uLong(n));
      std::vector<uint8_t> c(size);
      EXPECT_EQ(compress2(c.data(), &size, data.data() + at, uLong(n), 6), Z_OK);
      c.resize(size);
      blocks.push_back(c);
    }
    putHeader(header, blocks.size());
    putHeader(header, e_.block_size);
    putHeader(header, data.size() % e_.block_size);
    std::vector<uint8_t> all;
    for (const auto& c : blocks) {
      putHeader(header, c.size());
      all.insert(all.end(), c.begin(), c.end());
    }
    return bytes(header) + bytes(all);
  }

  Encoding e_;
  std::string appended_;
};

// A unit square (a quad: two triangles) and a triangle above it, with normals and RGB colours.
std::string squareAndTriangle(VtpWriter& w, bool int64_cells) {
  const std::vector<float> points = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1};
  const std::vector<float> normals = {0, 0, 2, 0, 0, 2, 0, 0, 2, 0, 0, 2, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  std::vector<uint8_t> rgb;
  for (int i = 0; i < 7; ++i) rgb.insert(rgb.end(), {uint8_t(255), uint8_t(i * 10), 0});
  std::string piece = "<Piece NumberOfPoints=\"7\" NumberOfPolys=\"2\">\n<PointData Normals=\"N\" Scalars=\"colour\">\n";
  piece += w.array("Float32", "N", 3, normals);
  piece += w.array("UInt8", "colour", 3, rgb);
  piece += "</PointData>\n<Points>\n" + w.array("Float32", "Points", 3, points) + "</Points>\n<Polys>\n";
  if (int64_cells) {
    piece += w.array("Int64", "connectivity", 1, std::vector<int64_t>{0, 1, 2, 3, 4, 5, 6});
    piece += w.array("Int64", "offsets", 1, std::vector<int64_t>{4, 7});
  } else {
    piece += w.array("Int32", "connectivity", 1, std::vector<int32_t>{0, 1, 2, 3, 4, 5, 6});
    piece += w.array("Int32", "offsets", 1, std::vector<int32_t>{0, 4, 7});  // VTK 9's leading 0
  }
  return piece + "</Polys>\n</Piece>\n";
}

void expectSquareAndTriangle(const Mesh& m, const std::string& what) {
  ASSERT_EQ(m.positions.size(), 7u) << what;
  ASSERT_EQ(m.triangles.size(), 3u) << what;
  EXPECT_EQ(m.triangles[0], Eigen::Vector3i(0, 1, 2)) << what;
  EXPECT_EQ(m.triangles[1], Eigen::Vector3i(0, 2, 3)) << what;
  EXPECT_EQ(m.triangles[2], Eigen::Vector3i(4, 5, 6)) << what;
  EXPECT_EQ(m.positions[6], Eigen::Vector3f(0, 1, 1)) << what;
  ASSERT_EQ(m.normals.size(), 7u) << what;
  EXPECT_EQ(m.normals[0], Eigen::Vector3f(0, 0, 1)) << what;  // normalised
  ASSERT_EQ(m.colors.size(), 7u) << what;
  EXPECT_FLOAT_EQ(m.colors[3].x(), 1.0f) << what;
  EXPECT_FLOAT_EQ(m.colors[3].y(), 30.0f / 255.0f) << what;
}

TEST(Vtp, EveryEncoding) {
  const fs::path dir = test::freshOutputDir("mesh_vtp_encodings");
  std::vector<std::pair<std::string, Encoding>> cases = {{"ascii", {}}};
  for (const char* format : {"binary", "appended"})
    for (bool raw : {false, true})
      for (bool zlib : {false, true})
        for (bool header64 : {false, true}) {
          if (raw && std::string(format) == "binary") continue;
          Encoding e{.format = format, .raw = raw, .zlib = zlib, .header64 = header64};
          cases.push_back({std::string(format) + (raw ? "_raw" : "") + (zlib ? "_zlib" : "") +
                               (header64 ? "_u64" : "_u32"), e});
        }
  cases.push_back({"binary_zlib_bigendian", {.format = "binary", .zlib = true, .big_endian = true}});
  cases.push_back({"appended_raw_bigendian", {.format = "appended", .raw = true, .big_endian = true}});
  for (const auto& [name, e] : cases) {
    for (bool int64_cells : {false, true}) {
      VtpWriter w(e);
      const std::string piece = squareAndTriangle(w, int64_cells);
      const fs::path path = dir / (name + (int64_cells ? "_i64" : "_i32") + ".vtp");
      std::ofstream(path, std::ios::binary) << w.file(piece);
      std::vector<std::string> warnings;
      expectSquareAndTriangle(mesh::loadMesh(path.string(), &warnings), path.filename().string());
      EXPECT_TRUE(warnings.empty());
    }
  }
}

TEST(Vtp, StripsAndComputedNormals) {
  const fs::path path = test::freshOutputDir("mesh_vtp_strips") / "strip.VTP";
  VtpWriter w({});
  std::string piece = "<Piece NumberOfPoints=\"4\" NumberOfStrips=\"1\">\n<Points>\n" +
                      w.array("Float64", "Points", 3, std::vector<double>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}) +
                      "</Points>\n<Strips>\n" + w.array("Int32", "connectivity", 1, std::vector<int32_t>{0, 1, 2, 3}) +
                      w.array("Int32", "offsets", 1, std::vector<int32_t>{4}) + "</Strips>\n</Piece>\n";
  std::ofstream(path) << w.file(piece);
  const Mesh m = mesh::loadMesh(path.string());
  ASSERT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.triangles[1], Eigen::Vector3i(2, 1, 3));  // the second strip triangle flipped back
  for (const auto& n : m.normals) EXPECT_NEAR((n - Eigen::Vector3f(0, 0, 1)).norm(), 0.0f, 1e-6f);
}

// A YCB mesh written as compressed appended .vtp (what VTK's writer does by default) reads back
// exactly: positions, normals, triangles.
TEST(Vtp, YcbMeshRoundTrip) {
  VKLABEL_REQUIRE_DATA(obj, "ycb-models/003_cracker_box/textured.obj");
  const Mesh m = mesh::loadMesh(obj.string());
  VtpWriter w({.format = "appended", .zlib = true, .header64 = true, .block_size = 32768});
  std::vector<float> points, normals;
  for (size_t i = 0; i < m.positions.size(); ++i)
    for (int k = 0; k < 3; ++k) points.push_back(m.positions[i][k]), normals.push_back(m.normals[i][k]);
  std::vector<int64_t> connectivity, offsets;
  for (const auto& t : m.triangles) {
    connectivity.insert(connectivity.end(), {t[0], t[1], t[2]});
    offsets.push_back(int64_t(connectivity.size()));
  }
  std::string piece = "<Piece NumberOfPoints=\"" + std::to_string(m.positions.size()) + "\" NumberOfPolys=\"" +
                      std::to_string(m.triangles.size()) + "\">\n<PointData Normals=\"Normals\">\n" +
                      w.array("Float32", "Normals", 3, normals) + "</PointData>\n<Points>\n" +
                      w.array("Float32", "Points", 3, points) + "</Points>\n<Polys>\n" +
                      w.array("Int64", "connectivity", 1, connectivity) + w.array("Int64", "offsets", 1, offsets) +
                      "</Polys>\n</Piece>\n";
  const fs::path path = test::freshOutputDir("mesh_vtp_ycb") / "003_cracker_box.vtp";
  std::ofstream(path, std::ios::binary) << w.file(piece);
  const Mesh r = mesh::loadMesh(path.string());
  EXPECT_EQ(r.positions, m.positions);
  EXPECT_EQ(r.triangles, m.triangles);
  ASSERT_EQ(r.normals.size(), m.normals.size());
  for (size_t i = 0; i < r.normals.size(); ++i) ASSERT_NEAR((r.normals[i] - m.normals[i]).norm(), 0.0f, 1e-6f) << i;
  EXPECT_NEAR(mesh::surfaceArea(r), mesh::surfaceArea(m), 1e-9);
}

TEST(Vtp, Errors) {
  const fs::path dir = test::freshOutputDir("mesh_vtp_errors");
  const auto error = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name, std::ios::binary) << text;
    try {
      mesh::loadMesh((dir / name).string());
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const auto has = [](const std::string& message, const std::string& part) {
    EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
  };
  has(error("ug.vtp", "<VTKFile type=\"UnstructuredGrid\"></VTKFile>"),
      "ug.vtp:1: not a VTK XML PolyData file");
  has(error("cut.vtp", "<VTKFile type=\"PolyData\">\n<PolyData>\n<Piece>"), "cut.vtp:3: file ends inside <Piece>");
  const std::string points = "<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">"
                             "0 0 0 1 0 0 0 1 0</DataArray></Points>\n";
  has(error("range.vtp", "<VTKFile type=\"PolyData\"><PolyData><Piece>" + points +
                             "<Polys>\n<DataArray type=\"Int32\" Name=\"connectivity\">0 1 3</DataArray>"
                             "<DataArray type=\"Int32\" Name=\"offsets\">3</DataArray></Polys></Piece></PolyData></VTKFile>"),
      "range.vtp:3: Polys cell 0: point 3 out of range (3 points)");
  has(error("word.vtp", "<VTKFile type=\"PolyData\"><PolyData><Piece>\n<Points><DataArray type=\"Float32\" "
                            "NumberOfComponents=\"3\">0 0 x</DataArray></Points></Piece></PolyData></VTKFile>"),
      "word.vtp:2: DataArray '': 'x' is not a number");
  has(error("lz4.vtp", "<VTKFile type=\"PolyData\" compressor=\"vtkLZ4DataCompressor\"></VTKFile>"),
      "compressor 'vtkLZ4DataCompressor' is not supported");
  has(error("empty.vtp", "<VTKFile type=\"PolyData\"><PolyData><Piece>" + points + "</Piece></PolyData></VTKFile>"),
      "empty.vtp: mesh has no triangles");
}

}  // namespace
}  // namespace vklabel
