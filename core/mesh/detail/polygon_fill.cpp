#include "core/mesh/detail/polygon_fill.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vklabel::mesh::detail {
namespace {

using Points = std::vector<Eigen::Vector2d>;

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// Inside or on the boundary of the triangle, either winding.
bool inTriangle(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const double d1 = cross(a, b, p), d2 = cross(b, c, p), d3 = cross(c, a, p);
  return !((d1 < 0 || d2 < 0 || d3 < 0) && (d1 > 0 || d2 > 0 || d3 > 0));
}

// Even-odd ray casting.
bool inLoop(const Eigen::Vector2d& p, const Points& pts, const std::vector<int>& loop) {
  bool inside = false;
  for (size_t i = 0, j = loop.size() - 1; i < loop.size(); j = i++) {
    const Eigen::Vector2d& a = pts[size_t(loop[i])];
    const Eigen::Vector2d& b = pts[size_t(loop[j])];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y()))
      inside = !inside;
  }
  return inside;
}

size_t maxXVertex(const Points& pts, const std::vector<int>& loop) {
  size_t best = 0;
  for (size_t i = 1; i < loop.size(); ++i)
    if (pts[size_t(loop[i])].x() > pts[size_t(loop[best])].x()) best = i;
  return best;
}

// Eberly's bridge: from the hole's rightmost vertex M along +x to the first outer edge, then to a
// vertex P of the outer loop that M sees; the loop becomes ... P, M, hole..., M, P, ...
void bridgeHole(const Points& pts, std::vector<int>& outer, const std::vector<int>& hole) {
  const size_t mi = maxXVertex(pts, hole);
  const Eigen::Vector2d M = pts[size_t(hole[mi])];
  const size_t n = outer.size();
  double hit_x = std::numeric_limits<double>::infinity();
  size_t p = n;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = pts[size_t(outer[i])];
    const Eigen::Vector2d& b = pts[size_t(outer[(i + 1) % n])];
    if ((a.y() > M.y()) == (b.y() > M.y())) continue;
    const double x = a.x() + (M.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
    if (x >= M.x() && x < hit_x) hit_x = x, p = a.x() > b.x() ? i : (i + 1) % n;
  }
  if (p == n) return;  // not inside after all (degenerate input): leave the hole open
  const Eigen::Vector2d I(hit_x, M.y());
  const Eigen::Vector2d P = pts[size_t(outer[p])];
  // A reflex outer vertex inside the triangle M I P would block the view; take the one with the
  // smallest angle to the ray instead.
  double best_angle = std::numeric_limits<double>::infinity();
  for (size_t j = 0; j < n; ++j) {
    const Eigen::Vector2d& q = pts[size_t(outer[j])];
    if (j == p || q == P) continue;
    const bool reflex = cross(pts[size_t(outer[(j + n - 1) % n])], q, pts[size_t(outer[(j + 1) % n])]) <= 0;
    if (!reflex || !inTriangle(q, M, I, P)) continue;
    const double angle = std::atan2(std::abs(q.y() - M.y()), q.x() - M.x());
    if (angle < best_angle) best_angle = angle, p = j;
  }
  std::vector<int> merged(outer.begin(), outer.begin() + std::ptrdiff_t(p) + 1);
  for (size_t k = 0; k <= hole.size(); ++k) merged.push_back(hole[(mi + k) % hole.size()]);
  merged.insert(merged.end(), outer.begin() + std::ptrdiff_t(p), outer.end());
  outer = std::move(merged);
}

void clipEars(const Points& pts, std::vector<int> v, std::vector<std::array<int, 3>>& out) {
  size_t cursor = 0;
  while (v.size() > 3) {
    const size_t n = v.size();
    size_t ear = n, fallback = 0;
    double fallback_cross = -std::numeric_limits<double>::infinity();
    for (size_t step = 0; step < n && ear == n; ++step) {
      const size_t k = (cursor + step) % n;
      const Eigen::Vector2d& a = pts[size_t(v[(k + n - 1) % n])];
      const Eigen::Vector2d& b = pts[size_t(v[k])];
      const Eigen::Vector2d& c = pts[size_t(v[(k + 1) % n])];
      const double turn = cross(a, b, c);
      if (turn > fallback_cross) fallback_cross = turn, fallback = k;
      if (turn <= 0) continue;
      bool empty = true;
      for (size_t j = 0; j < n && empty; ++j) {
        const Eigen::Vector2d& q = pts[size_t(v[j])];
        if (q == a || q == b || q == c) continue;  // the corners and their bridge copies
        empty = !inTriangle(q, a, b, c);
      }
      if (empty) ear = k;
    }
    // No clean ear (self-intersecting or degenerate loop): clip the most convex corner anyway, so
    // every boundary edge still gets exactly one cap triangle.
    if (ear == n) ear = fallback;
    out.push_back({v[(ear + n - 1) % n], v[ear], v[(ear + 1) % n]});
    v.erase(v.begin() + std::ptrdiff_t(ear));
    cursor = ear == 0 ? 0 : ear - 1;
  }
  if (v.size() == 3) out.push_back({v[0], v[1], v[2]});
}

}  // namespace

double signedArea2(const Points& points, const std::vector<int>& loop) {
  double a = 0;
  for (size_t i = 0, j = loop.size() - 1; i < loop.size(); j = i++) {
    const Eigen::Vector2d& p = points[size_t(loop[j])];
    const Eigen::Vector2d& q = points[size_t(loop[i])];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return a;
}

std::vector<std::array<int, 3>> fillPolygons(const Points& points, const std::vector<std::vector<int>>& loops) {
  std::vector<size_t> outers, holes;
  std::vector<double> area(loops.size());
  for (size_t i = 0; i < loops.size(); ++i) {
    if (loops[i].size() < 3) continue;
    area[i] = signedArea2(points, loops[i]);
    (area[i] > 0 ? outers : holes).push_back(i);
  }
  std::vector<std::vector<size_t>> holes_of(loops.size());
  for (size_t h : holes) {
    size_t owner = loops.size();
    for (size_t o : outers)
      if (inLoop(points[size_t(loops[h][0])], points, loops[o]) && (owner == loops.size() || area[o] < area[owner]))
        owner = o;
    if (owner < loops.size()) holes_of[owner].push_back(h);
  }
  std::vector<std::array<int, 3>> out;
  for (size_t o : outers) {
    std::vector<int> loop = loops[o];
    // Rightmost holes first, so later bridges never cross earlier ones.
    std::vector<size_t>& hs = holes_of[o];
    std::sort(hs.begin(), hs.end(), [&](size_t a, size_t b) {
      return points[size_t(loops[a][maxXVertex(points, loops[a])])].x() >
             points[size_t(loops[b][maxXVertex(points, loops[b])])].x();
    });
    for (size_t h : hs) bridgeHole(points, loop, loops[h]);
    clipEars(points, std::move(loop), out);
  }
  return out;
}

}  // namespace vklabel::mesh::detail
