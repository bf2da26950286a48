// STL, ascii and binary. STL stores a triangle soup; vertices are welded by exact position so the
// mesh is connected (smooth normals, a meaningful vertex count). The facet normals are ignored:
// exporters often write zeros, and loadMesh computes vertex normals from the winding anyway.
#include <unordered_map>

#include "core/io/files.h"
#include "core/io/text_parse.h"
#include "core/mesh/detail/helpers.h"
#include "core/types/error.h"

namespace vklabel::mesh::detail {
namespace {

class Welder {
 public:
  explicit Welder(Mesh& mesh) : mesh_(mesh) {}
  int add(const Eigen::Vector3f& p) {
    const auto [it, inserted] = index_.try_emplace(PositionKey(p), int(mesh_.positions.size()));
    if (inserted) mesh_.positions.push_back(p);
    return it->second;
  }

 private:
  Mesh& mesh_;
  std::unordered_map<PositionKey, int, PositionKeyHash> index_;
};

void parseBinary(const std::string& path, std::string_view data, uint32_t count, Mesh& mesh) {
  Welder weld(mesh);
  mesh.triangles.reserve(count);
  for (uint32_t t = 0; t < count; ++t) {
    const char* rec = data.data() + 84 + size_t(t) * 50 + 12;  // skip the facet normal
    int idx[3];
    for (int k = 0; k < 3; ++k) {
      float xyz[3];
      std::memcpy(xyz, rec + 12 * k, 12);  // little-endian floats, as the host
      VKL_CHECK(std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && std::isfinite(xyz[2]))
          << path << ": triangle " << t << ": non-finite vertex";
      idx[k] = weld.add(Eigen::Vector3f(xyz[0], xyz[1], xyz[2]));
    }
    mesh.triangles.emplace_back(idx[0], idx[1], idx[2]);
  }
}

void parseAscii(const std::string& path, std::string_view text, Mesh& mesh) {
  Welder weld(mesh);
  io::LineReader lines(text);
  std::string_view line;
  std::vector<int> loop;
  bool in_loop = false;
  while (lines.next(line)) {
    auto bad = [&](const std::string& what) {
      VKL_FAIL() << path << ":" << lines.number() << ": " << what << ": '" << io::trim(line) << "'";
    };
    std::string_view rest = line;
    const std::string_view key = io::nextToken(rest);
    if (key == "vertex") {
      if (!in_loop) bad("vertex outside 'outer loop'");
      Eigen::Vector3f p;
      for (int i = 0; i < 3; ++i)
        if (!io::parseNumber(io::nextToken(rest), p[i])) bad("expected 'vertex x y z'");
      loop.push_back(weld.add(p));
    } else if (key == "outer") {
      in_loop = true;
      loop.clear();
    } else if (key == "endloop") {
      if (loop.size() < 3) bad("a facet needs at least 3 vertices");
      for (size_t i = 1; i + 1 < loop.size(); ++i) mesh.triangles.emplace_back(loop[0], loop[i], loop[i + 1]);
      in_loop = false;
    } else if (key != "solid" && key != "endsolid" && key != "facet" && key != "endfacet" && !key.empty()) {
      bad("unknown keyword");
    }
  }
}

}  // namespace

Mesh parseStl(const std::string& path) {
  const std::string data = io::readTextFile(path);
  Mesh mesh;
  // Binary first: its 80-byte header may well start with "solid" too; the size is the tell.
  uint32_t count = 0;
  if (data.size() >= 84) std::memcpy(&count, data.data() + 80, 4);
  if (data.size() >= 84 && data.size() == 84 + uint64_t(count) * 50) {
    parseBinary(path, data, count, mesh);
  } else {
    std::string_view head = data;
    VKL_CHECK(io::nextToken(head) == "solid")
        << path << ": not an STL file (no 'solid' for ascii; size " << data.size()
        << " is not 84 + 50 x triangle count for binary)";
    parseAscii(path, data, mesh);
  }
  return mesh;
}

}  // namespace vklabel::mesh::detail
