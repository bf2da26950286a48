#include "core/mesh/sampling.h"

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "core/mesh/geometry.h"
#include "core/types/error.h"

namespace vklabel::mesh {

std::vector<SurfacePoint> sampleSurface(const Mesh& mesh, double spacing_m, uint32_t seed) {
  VKL_CHECK(spacing_m > 0 && std::isfinite(spacing_m))
      << "sampleSurface: spacing must be a positive number of metres, got " << spacing_m;
  const double density = 1.0 / (spacing_m * spacing_m);
  std::mt19937 rng(seed);  // the engine's output sequence is fixed by the standard
  const auto uniform = [&rng] { return double(rng()) * (1.0 / 4294967296.0); };  // [0, 1)

  const double area = surfaceArea(mesh);
  const double expected = area * density;
  constexpr double kMaxPoints = 1e8;  // ~2.4 GB of points: surely a unit mistake
  VKL_CHECK(expected <= kMaxPoints) << "sampleSurface: mesh '" << mesh.name << "' (" << area << " m^2) at spacing "
                                    << spacing_m << " m would give " << expected << " points";

  std::vector<SurfacePoint> points;
  points.reserve(size_t(expected) + mesh.triangles.size() / 2 + 1);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.positions[size_t(t[0])].cast<double>();
    const Eigen::Vector3d ab = mesh.positions[size_t(t[1])].cast<double>() - a;
    const Eigen::Vector3d ac = mesh.positions[size_t(t[2])].cast<double>() - a;
    const Eigen::Vector3d cross = ab.cross(ac);
    const double twice_area = cross.norm();
    const double e = 0.5 * twice_area * density;
    const double whole = std::floor(e);
    const int n = int(whole) + (uniform() < e - whole ? 1 : 0);
    if (n == 0) continue;
    const Eigen::Vector3f normal = (cross / twice_area).cast<float>();
    for (int k = 0; k < n; ++k) {
      // Uniform in the triangle: sqrt on the first coordinate undoes the crowding at vertex a.
      const double s = std::sqrt(uniform()), r = uniform();
      const Eigen::Vector3d p = a + s * ((1 - r) * ab + r * ac);
      points.push_back({p.cast<float>(), normal});
    }
  }
  return points;
}

}  // namespace vklabel::mesh
