#include "core/mesh/object_cutout.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "core/mesh/detail/helpers.h"
#include "core/mesh/detail/polygon_fill.h"
#include "core/mesh/geometry.h"
#include "core/types/error.h"

namespace vklabel::mesh {
namespace {

// The mesh being cut, in the table frame, one vertex per position.
struct TableMesh {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3f> colors;
  std::vector<char> on_cut;  // made by the cut at table height (the bottom rim)
  std::vector<Eigen::Vector3i> triangles;

  int addVertex(const Eigen::Vector3d& p, const Eigen::Vector3f& c, bool cut) {
    positions.push_back(p);
    colors.push_back(c);
    on_cut.push_back(char(cut));
    return int(positions.size() - 1);
  }
};

uint64_t edgeKey(int a, int b) { return uint64_t(uint32_t(a)) << 32 | uint32_t(b); }

// Welding makes a triangle soup (or an OBJ split at UV seams) connected, which the largest-part
// choice and the rim search need.
TableMesh weldInTable(const Mesh& mesh, const Eigen::Isometry3d& T_table_world) {
  TableMesh out;
  std::unordered_map<detail::PositionKey, int, detail::PositionKeyHash> index;
  std::vector<int> remap(mesh.positions.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const auto [it, inserted] = index.try_emplace(detail::PositionKey(mesh.positions[i]), int(out.positions.size()));
    if (inserted) out.addVertex(T_table_world * mesh.positions[i].cast<double>(), detail::vertexColor(mesh, i), false);
    remap[i] = it->second;
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3i w(remap[size_t(t[0])], remap[size_t(t[1])], remap[size_t(t[2])]);
    if (w[0] != w[1] && w[1] != w[2] && w[0] != w[2]) out.triangles.push_back(w);
  }
  return out;
}

// Triangles with every corner in the crop, clipped to z > height. Cut edges share their new
// vertex, so the rim is one connected boundary.
TableMesh cropAndClip(const TableMesh& in, const CutoutCrop& crop, const Eigen::Vector3d& click_table, double height) {
  // No vertex exactly on the plane, so every corner is strictly above or below it.
  for (const Eigen::Vector3d& p : in.positions)
    if (p.z() == height) height = std::nextafter(height, 1.0);
  // Corners below the cut are not held to the box's height range: a box from z = 0 must not lose
  // the walls whose lowest corners are a rounding error below the table.
  const auto inCrop = [&](const Eigen::Vector3d& p) {
    if (!crop.box_table) return (p.head<2>() - click_table.head<2>()).norm() <= crop.radius_m;
    const Eigen::AlignedBox3d& b = *crop.box_table;
    return (p.head<2>().array() >= b.min().head<2>().array()).all() &&
           (p.head<2>().array() <= b.max().head<2>().array()).all() &&
           (p.z() < height || (p.z() >= b.min().z() && p.z() <= b.max().z()));
  };
  TableMesh out;
  std::vector<int> kept(in.positions.size(), -1);
  std::unordered_map<uint64_t, int> cut_vertex;
  const auto keep = [&](int i) {
    if (kept[size_t(i)] < 0) kept[size_t(i)] = out.addVertex(in.positions[size_t(i)], in.colors[size_t(i)], false);
    return kept[size_t(i)];
  };
  const auto cut = [&](int a, int b) {
    const auto [it, inserted] = cut_vertex.try_emplace(edgeKey(std::min(a, b), std::max(a, b)), 0);
    if (inserted) {
      const Eigen::Vector3d &pa = in.positions[size_t(a)], &pb = in.positions[size_t(b)];
      const double t = (height - pa.z()) / (pb.z() - pa.z());
      Eigen::Vector3d p = pa + t * (pb - pa);
      p.z() = height;
      const Eigen::Vector3f c = in.colors[size_t(a)] + float(t) * (in.colors[size_t(b)] - in.colors[size_t(a)]);
      it->second = out.addVertex(p, c, true);
    }
    return it->second;
  };
  for (const Eigen::Vector3i& t : in.triangles) {
    bool above[3], inside = true;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = in.positions[size_t(t[k])];
      inside = inside && inCrop(p);
      above[k] = p.z() > height;
    }
    if (!inside || !(above[0] || above[1] || above[2])) continue;
    // Sutherland-Hodgman against the plane: the winding is kept.
    int poly[4], n = 0;
    for (int k = 0; k < 3; ++k) {
      const int k1 = (k + 1) % 3;
      if (above[k]) poly[n++] = keep(t[k]);
      if (above[k] != above[k1]) poly[n++] = cut(t[k], t[k1]);
    }
    for (int k = 1; k + 1 < n; ++k) out.triangles.emplace_back(poly[0], poly[k], poly[k + 1]);
  }
  return out;
}

int findRoot(std::vector<int>& parent, int i) {
  while (parent[size_t(i)] != i) i = parent[size_t(i)] = parent[size_t(parent[size_t(i)])];
  return i;
}

// The connected part (shared vertices) with the largest area, vertices compacted. Area, not the
// triangle count: a finely meshed neighbour's edge in the crop must not beat a coarse object.
TableMesh largestPart(const TableMesh& in, size_t& dropped_parts, size_t& dropped_triangles) {
  std::vector<int> parent(in.positions.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (const Eigen::Vector3i& t : in.triangles)
    for (int k = 1; k < 3; ++k) parent[size_t(findRoot(parent, t[k]))] = findRoot(parent, t[0]);
  struct Part {
    double area = 0;
    size_t triangles = 0;
  };
  std::unordered_map<int, Part> parts;
  for (const Eigen::Vector3i& t : in.triangles) {
    Part& p = parts[findRoot(parent, t[0])];
    const Eigen::Vector3d &a = in.positions[size_t(t[0])], &b = in.positions[size_t(t[1])], &c = in.positions[size_t(t[2])];
    p.area += 0.5 * (b - a).cross(c - a).norm();
    ++p.triangles;
  }
  const auto best = std::max_element(parts.begin(), parts.end(), [](const auto& a, const auto& b) {
    return a.second.area < b.second.area || (a.second.area == b.second.area && a.first > b.first);  // ties: deterministic
  });
  dropped_parts = parts.size() - 1;
  dropped_triangles = in.triangles.size() - best->second.triangles;
  TableMesh out;
  std::vector<int> remap(in.positions.size(), -1);
  for (const Eigen::Vector3i& t : in.triangles) {
    if (findRoot(parent, t[0]) != best->first) continue;
    Eigen::Vector3i w;
    for (int k = 0; k < 3; ++k) {
      int& r = remap[size_t(t[k])];
      if (r < 0) r = out.addVertex(in.positions[size_t(t[k])], in.colors[size_t(t[k])], in.on_cut[size_t(t[k])]);
      w[k] = r;
    }
    out.triangles.push_back(w);
  }
  return out;
}

// Boundary loops along the rim: boundary edges (no opposite half-edge) between cut vertices,
// chained head to tail. Chains that do not close are counted in *open_chains.
std::vector<std::vector<int>> rimLoops(const TableMesh& m, size_t* open_chains) {
  std::unordered_set<uint64_t> half_edges;
  for (const Eigen::Vector3i& t : m.triangles)
    for (int k = 0; k < 3; ++k) half_edges.insert(edgeKey(t[k], t[(k + 1) % 3]));
  std::vector<std::vector<int>> next(m.positions.size());
  for (const Eigen::Vector3i& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      if (m.on_cut[size_t(a)] && m.on_cut[size_t(b)] && !half_edges.count(edgeKey(b, a))) next[size_t(a)].push_back(b);
    }
  std::vector<std::vector<int>> loops;
  *open_chains = 0;
  for (size_t start = 0; start < next.size(); ++start) {
    while (!next[start].empty()) {
      std::vector<int> loop{int(start)};
      int cur = next[start].back();
      next[start].pop_back();
      while (cur != int(start) && !next[size_t(cur)].empty()) {
        loop.push_back(cur);
        const int following = next[size_t(cur)].back();
        next[size_t(cur)].pop_back();
        cur = following;
      }
      if (cur == int(start)) loops.push_back(std::move(loop));
      else ++*open_chains;
    }
  }
  return loops;
}

}  // namespace

std::string CutoutCrop::describe() const {
  std::ostringstream s;
  s.precision(4);
  if (box_table) {
    const Eigen::Vector3d &a = box_table->min(), &b = box_table->max();
    s << "box " << a.x() << "," << a.y() << "," << a.z() << " to " << b.x() << "," << b.y() << "," << b.z()
      << " (table frame)";
  } else if (click_world) {
    s << "click " << click_world->x() << "," << click_world->y() << "," << click_world->z() << " radius " << radius_m
      << " m";
  } else {
    s << "no crop";
  }
  return s.str();
}

ObjectCutout cutOutObject(const Mesh& scene_mesh, const Eigen::Isometry3d& T_world_table, const CutoutCrop& crop,
                          const CutoutOptions& options) {
  VKL_CHECK(crop.box_table || crop.click_world) << "object cut-out: give a click point or a box";
  VKL_CHECK(crop.box_table || crop.radius_m > 0) << crop.describe() << ": the radius must be positive";
  VKL_CHECK(options.table_clearance_m >= 0) << "object cut-out: the table clearance must not be negative";
  const Eigen::Isometry3d T_table_world = T_world_table.inverse();
  const Eigen::Vector3d click_table = crop.click_world ? T_table_world * *crop.click_world : Eigen::Vector3d::Zero();

  ObjectCutout result;
  const TableMesh cropped =
      cropAndClip(weldInTable(scene_mesh, T_table_world), crop, click_table, options.table_clearance_m);
  result.cropped_triangles = cropped.triangles.size();
  VKL_CHECK(!cropped.triangles.empty())
      << crop.describe() << ": no surface of the scene mesh '" << scene_mesh.name << "' in the crop higher than "
      << options.table_clearance_m << " m above the table; click on the object, or widen the radius or box";
  TableMesh part = largestPart(cropped, result.dropped_parts, result.dropped_triangles);

  // Close the bottom: the rim drops to the table (extending the walls straight down) and each rim
  // loop gets a cap facing down. Outer rims run counter-clockwise seen from above, rims of holes
  // in the footprint (a ring foot) clockwise; the cap is the region between them.
  size_t open_chains = 0;
  const std::vector<std::vector<int>> loops = rimLoops(part, &open_chains);
  result.bottom_loops = loops.size();
  std::vector<Eigen::Vector2d> xy(part.positions.size());
  for (size_t i = 0; i < part.positions.size(); ++i) {
    if (part.on_cut[i]) part.positions[i].z() = 0.0;
    xy[i] = part.positions[i].head<2>();
  }
  for (const std::array<int, 3>& t : detail::fillPolygons(xy, loops)) part.triangles.emplace_back(t[0], t[2], t[1]);
  if (loops.empty() && open_chains == 0)
    result.warnings.push_back(crop.describe() + ": the object does not reach the table (no rim at table height), so "
                                                "its bottom stays as scanned");
  if (open_chains > 0)
    result.warnings.push_back(crop.describe() + ": " + std::to_string(open_chains) +
                              " pieces of the rim at table height do not close into loops (a side the scan did not "
                              "see, holes in it there, or a crop that cuts through the object: widen it), so the "
                              "bottom is left open along them");

  // Object frame: bottom centre (the footprint's bounding-box centre, on the table), table axes.
  Eigen::Vector2d lo = xy.front(), hi = lo;
  for (const Eigen::Vector3d& p : part.positions) lo = lo.cwiseMin(p.head<2>()), hi = hi.cwiseMax(p.head<2>());
  const Eigen::Vector3d origin_table(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), 0.0);
  result.T_world_object = T_world_table * Eigen::Translation3d(origin_table);

  Mesh mesh;
  mesh.name = scene_mesh.name.empty() ? "object" : scene_mesh.name + " cut-out";
  mesh.positions.reserve(part.positions.size());
  for (const Eigen::Vector3d& p : part.positions) mesh.positions.push_back((p - origin_table).cast<float>());
  mesh.colors = std::move(part.colors);
  mesh.triangles = std::move(part.triangles);
  computeVertexNormals(mesh);
  result.triangles_before_simplify = mesh.triangles.size();
  if (options.simplify) {
    SimplifyResult s = simplify(mesh, *options.simplify);
    result.mesh = std::move(s.mesh);
    result.simplify_error_m = s.error_m;
  } else {
    result.mesh = std::move(mesh);
  }
  return result;
}

}  // namespace vklabel::mesh
