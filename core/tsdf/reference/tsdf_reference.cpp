#include "core/tsdf/reference/tsdf_reference.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <set>

#include "core/mesh/geometry.h"
#include "core/tsdf/mc_table.h"
#include "core/tsdf/voxel_codec.h"

namespace vklabel::tsdf::reference {

namespace L = layout;

namespace {

constexpr int kSide = int(VKL_TSDF_BLOCK_SIDE);

bool insideCrop(const TsdfConfig& c, const Eigen::Vector3f& p) {
  if (!c.crop) return true;
  const Eigen::Vector3f q = c.crop->T_box_world.cast<float>() * p;
  return (q.array() >= c.crop->min_m.cast<float>().array()).all() &&
         (q.array() <= c.crop->max_m.cast<float>().array()).all();
}

Eigen::Vector3f unpack(uint32_t c) { return {float(c & 0xff), float((c >> 8) & 0xff), float((c >> 16) & 0xff)}; }
uint32_t pack(const Eigen::Vector3f& c) {
  const Eigen::Vector3f v = (c.array() + 0.5f).cwiseMax(0.0f).cwiseMin(255.0f);
  return uint32_t(v.x()) | (uint32_t(v.y()) << 8) | (uint32_t(v.z()) << 16);
}

// tsdf_common.glsl's sensor model, in float as there.
struct SensorModel {
  float a, b, z0, reference_sigma, trunc, sigmas, dropoff;
  explicit SensorModel(const TsdfConfig& c)
      : a(float(c.noise_a_m)), b(float(c.noise_b_per_m)), z0(float(c.noise_z0_m)),
        reference_sigma(c.weight_reference_m > 0 ? float(c.depthSigma(c.weight_reference_m)) : 0.0f),
        trunc(float(c.truncation())), sigmas(float(c.truncation_sigmas)),
        dropoff(c.weight_dropoff ? float(c.voxel_m) : 0.0f) {}
  float sigma(float z) const { return a + b * (z - z0) * (z - z0); }
  float truncation(float sigma) const { return std::max(trunc, sigmas * sigma); }
  float weight(float sigma) const { return reference_sigma <= 0.0f ? 1.0f : (reference_sigma / sigma) * (reference_sigma / sigma); }
  float dropoffFactor(float sdf, float mu, float sigma) const {
    if (dropoff <= 0.0f) return 1.0f;
    const float start = std::max(dropoff, 3.0f * sigma);
    return mu <= start || sdf >= -start ? 1.0f : (mu + sdf) / (mu - start);
  }
  static bool counts(float sdf, float sigma, float mu) { return sdf >= -mu - sigma; }
};

uint32_t seenCount(const VoxelValue& v) { return v.color >> VKL_TSDF_COUNT_SHIFT; }

Eigen::Vector3i cornerOffset(int c) { return {c & 1, (c >> 1) & 1, (c >> 2) & 1}; }

}  // namespace

ReferenceVolume::ReferenceVolume(const TsdfConfig& config) : config_(config) { validate(config); }

void ReferenceVolume::integrate(const Frame& f, const Eigen::Isometry3d& T_world_camera) {
  const Intrinsics& K = f.intrinsics;
  const Eigen::Isometry3f T = T_world_camera.cast<float>();
  const float voxel = float(config_.voxel_m), inv_trunc = 1.0f / float(config_.truncation());
  const SensorModel sensor(config_);
  const VoxelCodec codec(config_);
  const float min_d = float(config_.min_depth_m), max_d = float(config_.sampleDepthLimit()),
              max_z = float(config_.max_depth_m);
  const float block_m = voxel * float(kSide), step = 2.0f * voxel;
  const float fx = float(K.fx), fy = float(K.fy), cx = float(K.cx), cy = float(K.cy);
  std::set<BlockCoords, BlockLess> touched;
  const int stride = int(allocationStride(config_, K));
  for (int v = 0; v < K.height; v += stride) {
    for (int u = 0; u < K.width; u += stride) {
      const float d = f.depth.at(u, v);
      if (!(d >= min_d && d <= max_d)) continue;
      const Eigen::Vector3f ray((float(u) - cx) / fx, (float(v) - cy) / fy, 1.0f);
      const float mu = sensor.truncation(sensor.sigma(d));
      const float near = std::max(d - mu, 0.0f), far = std::min(d + mu, max_z);  // tsdf_allocate.comp
      const int steps = int(std::ceil((far - near) / step));
      for (int i = 0; i <= steps; ++i) {
        const Eigen::Vector3f q = T * (ray * std::min(near + float(i) * step, far));
        if (!insideCrop(config_, q)) continue;
        const BlockCoords b((q / block_m).array().floor().cast<int>());
        if (blockKey(b) != VKL_TSDF_EMPTY && touched.insert(b).second && !blocks_.count(b) &&
            blocks_.size() < config_.max_blocks)
          blocks_[b].assign(VKL_TSDF_BLOCK_VOXELS, L::Voxel{0u, 0u});
      }
    }
  }
  const Eigen::Isometry3f T_camera_world = T.inverse();
  for (const BlockCoords& b : touched) {
    auto it = blocks_.find(b);
    if (it == blocks_.end()) continue;  // the pool was full
    for (int z = 0; z < kSide; ++z)
      for (int y = 0; y < kSide; ++y)
        for (int x = 0; x < kSide; ++x) {
          const Eigen::Vector3f q = (b * kSide + Eigen::Vector3i(x, y, z)).cast<float>() * voxel;
          if (!insideCrop(config_, q)) continue;
          const Eigen::Vector3f c = T_camera_world * q;
          if (c.z() <= 0.0f || c.z() > max_z) continue;
          const int pu = int(std::floor(fx * c.x() / c.z() + cx + 0.5f)), pv = int(std::floor(fy * c.y() / c.z() + cy + 0.5f));
          if (pu < 0 || pv < 0 || pu >= K.width || pv >= K.height) continue;
          const float d = f.depth.at(pu, pv);
          if (!(d >= min_d && d <= max_d)) continue;
          const float sigma = sensor.sigma(d), mu = sensor.truncation(sigma);
          const float sdf = d - c.z();
          if (!SensorModel::counts(sdf, sigma, mu)) continue;
          const float wi = sensor.weight(sigma) * sensor.dropoffFactor(sdf, mu, sigma);
          if (wi <= 0.0f) continue;
          L::Voxel& stored = it->second[size_t(x + kSide * (y + kSide * z))];
          VoxelValue vox = codec.unpack(stored);
          const float w1 = vox.weight + wi;
          vox.tsdf = (vox.tsdf * vox.weight + std::clamp(sdf, -mu, mu) * inv_trunc * wi) / w1;
          const Eigen::Vector3f rgb = f.color.empty() ? Eigen::Vector3f::Constant(float(VKL_TSDF_NO_COLOR))
                                                      : Eigen::Vector3f(f.color.at(pu, pv, 0), f.color.at(pu, pv, 1),
                                                                        f.color.at(pu, pv, 2));
          const uint32_t seen = std::min(seenCount(vox) + 1u, 255u);
          vox.color = pack((unpack(vox.color) * vox.weight + rgb * wi) / w1) | (seen << VKL_TSDF_COUNT_SHIFT);
          vox.weight = std::min(w1, config_.max_weight);
          stored = codec.pack(vox);
        }
  }
}

Mesh ReferenceVolume::extractMesh() const {
  const McTable& table = mcTable();
  const float voxel = float(config_.voxel_m);
  const VoxelCodec codec(config_);
  // The voxel at global coordinates g, none where unallocated.
  auto voxelAt = [&](const Eigen::Vector3i& g) -> std::optional<VoxelValue> {
    const Eigen::Vector3i b(int(std::floor(float(g.x()) / kSide)), int(std::floor(float(g.y()) / kSide)),
                            int(std::floor(float(g.z()) / kSide)));
    const auto it = blocks_.find(b);
    if (it == blocks_.end()) return std::nullopt;
    const Eigen::Vector3i l = g - b * kSide;
    return codec.unpack(it->second[size_t(l.x() + kSide * (l.y() + kSide * l.z()))]);
  };
  Mesh mesh;
  mesh.name = "tsdf reference";
  // Vertex per (voxel, axis) edge, made on first use.
  std::map<std::pair<BlockCoords, int>, int, bool (*)(const std::pair<BlockCoords, int>&, const std::pair<BlockCoords, int>&)>
      vertex_of([](const std::pair<BlockCoords, int>& a, const std::pair<BlockCoords, int>& b) {
        return BlockLess{}(a.first, b.first) || (a.first == b.first && a.second < b.second);
      });
  auto vertex = [&](const Eigen::Vector3i& g, int axis) {
    const auto key = std::make_pair(BlockCoords(g), axis);
    if (auto it = vertex_of.find(key); it != vertex_of.end()) return it->second;
    const VoxelValue a = *voxelAt(g);
    Eigen::Vector3i n = g;
    n[axis] += 1;
    const VoxelValue o = *voxelAt(n);
    const float t = a.tsdf / (a.tsdf - o.tsdf);
    Eigen::Vector3f p = g.cast<float>();
    p[axis] += t;
    mesh.positions.push_back(p * voxel);
    const Eigen::Vector3f ca = unpack(a.color), co = unpack(o.color);
    mesh.colors.push_back(unpack(pack(ca + (co - ca) * t)) / 255.0f);
    vertex_of[key] = int(mesh.positions.size() - 1);
    return int(mesh.positions.size() - 1);
  };
  for (const auto& [b, voxels] : blocks_) {
    for (int i = 0; i < int(VKL_TSDF_BLOCK_VOXELS); ++i) {
      const Eigen::Vector3i g = b * kSide + Eigen::Vector3i(i % kSide, (i / kSide) % kSide, i / (kSide * kSide));
      int cube = 0;
      bool complete = true;
      for (int c = 0; c < 8 && complete; ++c) {
        const std::optional<VoxelValue> x = voxelAt(g + cornerOffset(c));
        complete = x && float(seenCount(*x)) >= config_.min_weight && x->weight >= float(config_.minNoiseWeight());
        if (complete && x->tsdf < 0.0f) cube |= 1 << c;
      }
      if (!complete) continue;
      for (int t = 0; t < table.triangles(cube); ++t) {
        Eigen::Vector3i tri;
        for (int k = 0; k < 3; ++k) {
          const int e = table.edge(cube, t, k);
          tri[k] = vertex(g + cornerOffset(edgeStart(e)), e / 4);
        }
        mesh.triangles.push_back(tri);
      }
    }
  }
  mesh::computeVertexNormals(mesh);
  return mesh;
}

}  // namespace vklabel::tsdf::reference
