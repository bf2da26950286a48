#include "core/align/model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/eval/pose_errors.h"
#include "core/mesh/object_library.h"
#include "core/mesh/sampling.h"
#include "core/types/error.h"

namespace vklabel::align {

namespace {

// Nearest-texel texture lookup at uv (OBJ convention: v up, repeat).
Eigen::Vector3f texel(const ImageRgb8& t, Eigen::Vector2f uv) {
  const auto wrap = [](float x) { return x - std::floor(x); };
  const int u = std::min(t.width - 1, int(wrap(uv.x()) * float(t.width)));
  const int v = std::min(t.height - 1, int((1.0f - wrap(uv.y())) * float(t.height)));
  return Eigen::Vector3f(t.at(u, v, 0), t.at(u, v, 1), t.at(u, v, 2)) / 255.0f;
}

// The colour of each sample: the texture at the UV interpolated in the sample's triangle, or the
// interpolated vertex colours. sampleSurface does not say which triangle a sample came from, so it
// is found among the triangles with the nearest centroids (the one whose plane and interior hold it).
std::vector<Eigen::Vector3f> sampleColors(const Mesh& mesh, const std::vector<SurfacePoint>& samples) {
  const bool textured = !mesh.texture.empty() && mesh.uvs.size() == mesh.positions.size();
  const bool colored = mesh.colors.size() == mesh.positions.size();
  if (!textured && !colored) return {};
  std::vector<Eigen::Vector3f> centroids;
  centroids.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles)
    centroids.push_back((mesh.positions[size_t(t[0])] + mesh.positions[size_t(t[1])] + mesh.positions[size_t(t[2])]) /
                        3.0f);
  const PointIndex index(std::move(centroids));
  std::vector<Eigen::Vector3f> out;
  out.reserve(samples.size());
  std::vector<uint32_t> near;
  for (const SurfacePoint& s : samples) {
    index.nearestK(s.position, 8, &near);
    Eigen::Vector3f best_w(1, 0, 0);
    uint32_t best_t = near.front();
    float best_err = std::numeric_limits<float>::max();
    for (uint32_t k : near) {
      const Eigen::Vector3i& t = mesh.triangles[k];
      const Eigen::Vector3f a = mesh.positions[size_t(t[0])], b = mesh.positions[size_t(t[1])],
                            c = mesh.positions[size_t(t[2])];
      // Barycentric coordinates of the point projected on the triangle's plane.
      const Eigen::Vector3f n = (b - a).cross(c - a);
      const float nn = n.squaredNorm();
      if (nn <= 0) continue;
      const float wb = (s.position - a).cross(c - a).dot(n) / nn, wc = (b - a).cross(s.position - a).dot(n) / nn;
      const Eigen::Vector3f w(1 - wb - wc, wb, wc);
      const float outside = -std::min(0.0f, w.minCoeff());
      const float err = std::abs((s.position - a).dot(n)) / std::sqrt(nn) + outside * std::sqrt(nn);
      if (err < best_err) best_err = err, best_w = w.cwiseMax(0.0f) / w.cwiseMax(0.0f).sum(), best_t = k;
    }
    const Eigen::Vector3i& t = mesh.triangles[best_t];
    if (textured) {
      const Eigen::Vector2f uv =
          best_w[0] * mesh.uvs[size_t(t[0])] + best_w[1] * mesh.uvs[size_t(t[1])] + best_w[2] * mesh.uvs[size_t(t[2])];
      out.push_back(texel(mesh.texture, uv));
    } else {
      out.push_back(best_w[0] * mesh.colors[size_t(t[0])] + best_w[1] * mesh.colors[size_t(t[1])] +
                    best_w[2] * mesh.colors[size_t(t[2])]);
    }
  }
  return out;
}

// Least-squares luminance gradient of each sample in its tangent plane, from its nearest samples
// (about a 5 mm patch at the default 2 mm spacing: the texture's edges, not its texel noise).
void luminanceGradients(ModelCloud& m) {
  m.luminance.reserve(m.colors.size());
  for (const Eigen::Vector3f& c : m.colors) m.luminance.push_back(luminance(c));
  m.luminance_gradients.assign(m.samples.size(), Eigen::Vector3f::Zero());
  std::vector<uint32_t> near;
  for (size_t i = 0; i < m.samples.size(); ++i) {
    const Eigen::Vector3f n = m.samples[i].normal, p = m.samples[i].position;
    const Eigen::Vector3f t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    m.index.nearestK(p, 12, &near);
    Eigen::Matrix2f A = Eigen::Matrix2f::Identity() * 1e-9f;
    Eigen::Vector2f b = Eigen::Vector2f::Zero();
    for (uint32_t j : near) {
      const Eigen::Vector3f d = m.samples[j].position - p;
      if (std::abs(d.dot(n)) > 0.5f * d.norm()) continue;  // across an edge of the shape
      const Eigen::Vector2f x(d.dot(t1), d.dot(t2));
      A += x * x.transpose();
      b += x * (m.luminance[j] - m.luminance[i]);
    }
    const Eigen::Vector2f g = A.ldlt().solve(b);
    m.luminance_gradients[i] = g.x() * t1 + g.y() * t2;
  }
}

}  // namespace

float luminance(const Eigen::Vector3f& rgb) { return 0.299f * rgb.x() + 0.587f * rgb.y() + 0.114f * rgb.z(); }

ModelCloud makeModelCloud(const Mesh& mesh, double spacing_m, uint32_t seed) {
  ModelCloud m;
  m.name = mesh.name;
  m.spacing = spacing_m;
  m.samples = mesh::sampleSurface(mesh, spacing_m, seed);
  VKL_CHECK(m.samples.size() >= 10) << "mesh '" << mesh.name << "': only " << m.samples.size() << " surface samples at "
                                    << spacing_m << " m spacing (is it in metres?)";
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(m.samples.size());
  for (const SurfacePoint& s : m.samples) {
    pts.push_back(s.position);
    m.centroid += s.position.cast<double>();
  }
  m.centroid /= double(m.samples.size());  // uniform samples: the area-weighted centroid
  for (const Eigen::Vector3f& p : pts) m.radius = std::max(m.radius, (p.cast<double>() - m.centroid).norm());
  m.index = PointIndex(std::move(pts));
  m.colors = sampleColors(mesh, m.samples);
  if (!m.colors.empty()) luminanceGradients(m);
  return m;
}

ModelCloud makeObjectModel(const ObjectClass& object, const Mesh& mesh) {
  ModelCloud m = makeModelCloud(mesh);
  m.symmetries = mesh::objectSymmetries(object, mesh);
  return m;
}

SurfaceDistance surfaceDistance(const ModelCloud& model, const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b,
                                size_t stride) {
  const Eigen::Isometry3f T_ba = (T_b.inverse() * T_a).cast<float>();
  const float far = float(2.0 * model.radius + 1.0);
  std::vector<double> d;
  d.reserve(model.samples.size() / std::max<size_t>(1, stride) + 1);
  for (size_t i = 0; i < model.samples.size(); i += std::max<size_t>(1, stride)) {
    float d2 = 0;
    model.index.nearest(T_ba * model.samples[i].position, far, &d2);
    d.push_back(std::sqrt(double(d2)));
  }
  SurfaceDistance out;
  if (d.empty()) return out;
  for (double x : d) out.mean_m += x;
  out.mean_m /= double(d.size());
  const size_t k = std::min(d.size() - 1, size_t(0.99 * double(d.size())));
  std::nth_element(d.begin(), d.begin() + long(k), d.end());
  out.p99_m = d[k];
  return out;
}

double symmetricAdd(const ModelCloud& model, const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b,
                    size_t stride) {
  std::vector<Eigen::Vector3d> pts;
  for (size_t i = 0; i < model.samples.size(); i += std::max<size_t>(1, stride))
    pts.push_back(model.samples[i].position.cast<double>());
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Isometry3d& S : eval::symmetryTransforms(model.symmetries))
    best = std::min(best, eval::add(T_a, T_b * S, pts));
  return best;
}

}  // namespace vklabel::align
