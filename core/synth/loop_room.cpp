// The loop-closure sequence: a room with boxes and spheres, a camera turning on the spot.
#include <cmath>

#include "core/render/shaded_renderer.h"
#include "core/synth/synth.h"

namespace vklabel::synth {

namespace {
constexpr double kPitch = 0.35;  // the first camera looks 20 degrees down
}

struct LoopRoom::Impl {
  Mesh room = makeTexturedBox({3.0f, 2.5f, 3.0f}, tileTexture(64, 3), 0.4f, true);
  Mesh box = makeBox({0.35f, 0.5f, 0.3f});
  Mesh sphere = makeSphere(0.2f, 16, 32);
  Eigen::Isometry3d T_room_world;  // the room is built in its own frame
  std::vector<render::ShadedItem> items;
  std::vector<Object> objects;
  render::ShadedRenderer renderer;
  Impl(const gpu::Context& ctx, const Intrinsics& K) : renderer(ctx, K) {
    T_room_world = Eigen::Isometry3d(Eigen::AngleAxisd(-kPitch, Eigen::Vector3d::UnitX()));
    items.push_back({renderer.addMesh(room), Eigen::Isometry3d::Identity(), 0});
    objects.push_back({&room, T_room_world.inverse()});
    for (int k = 0; k < 8; ++k) {
      const double a = 2 * M_PI * (k + 0.3) / 8, r = 0.8 + 0.2 * (k % 3);
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() << r * std::sin(a), 0.3 + 0.3 * (k % 2), r * std::cos(a);
      T.linear() = Eigen::AngleAxisd(0.5 + 0.4 * k, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
      const Mesh& m = (k % 2) ? sphere : box;
      items.push_back({renderer.addMesh(m), T, uint16_t(k + 1)});
      objects.push_back({&m, T_room_world.inverse() * T});
    }
  }
};

LoopRoom::LoopRoom(const gpu::Context& ctx, const Intrinsics& K, uint32_t noise_seed)
    : K_(K), noise_seed_(noise_seed), impl_(std::make_unique<Impl>(ctx, K)) {}
LoopRoom::~LoopRoom() = default;

std::vector<Eigen::Isometry3d> LoopRoom::path(int frames) {
  std::vector<Eigen::Isometry3d> poses;
  // About the room's vertical (y after the pitch of the first camera).
  const Eigen::AngleAxisd pitch(kPitch, Eigen::Vector3d::UnitX());
  const Eigen::Vector3d up = pitch * Eigen::Vector3d::UnitY();
  for (int i = 0; i <= frames; ++i) {
    const double a = 2 * M_PI * i / frames;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(a, -up).toRotationMatrix();
    T.translation() = pitch * Eigen::Vector3d(0.25 * std::sin(a), 0.02 * std::sin(3 * a), 0.25 * (1 - std::cos(a)));
    poses.push_back(T);
  }
  return poses;
}

Frame LoopRoom::frame(const Eigen::Isometry3d& T_world_camera, int index, bool noise) {
  const render::ShadedFrame f = impl_->renderer.render(impl_->T_room_world * T_world_camera, impl_->items);
  Frame out;
  out.index = index;
  out.timestamp = index / 30.0;
  out.color = f.rgb;
  out.intrinsics = K_;
  out.depth = f.depth;
  if (noise) {
    // The shaded colour's luminance stands in for the albedo (dark surfaces lose depth).
    ImageGray8 albedo(f.rgb.width, f.rgb.height);
    for (size_t i = 0; i < albedo.data.size(); ++i)
      albedo.data[i] = uint8_t((f.rgb.data[3 * i] + f.rgb.data[3 * i + 1] + f.rgb.data[3 * i + 2]) / 3);
    // The sensor model's pixel quantities are for a 640-pixel-wide image.
    DepthNoiseConfig nc;
    nc.noise_correlation_px *= K_.width / 640.0;
    nc.lateral_sigma_px *= K_.width / 640.0;
    out.depth = applyDepthNoise(f.depth, albedo, K_, nc, uint32_t(1000 + index) + 1000003u * noise_seed_);
  }
  return out;
}

const std::vector<LoopRoom::Object>& LoopRoom::objects() const { return impl_->objects; }

Mesh makeBox(const Eigen::Vector3f& size) {
  Mesh m;
  m.name = "box";
  const Eigen::Vector3f h = size / 2;
  for (int i = 0; i < 8; ++i)
    m.positions.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : f) {
    m.triangles.emplace_back(q[0], q[1], q[2]);
    m.triangles.emplace_back(q[0], q[2], q[3]);
  }
  return m;
}

Mesh makeSphere(float radius, int rings, int segments) {
  Mesh m;
  m.name = "sphere";
  for (int r = 0; r <= rings; ++r) {
    const float th = float(M_PI) * r / rings;
    // Exact poles: sin(float(pi)) is not 0, which would leave a hole of 1e-8 m at the bottom.
    const float ring = (r == 0 || r == rings) ? 0.0f : radius * std::sin(th);
    const float z = r == 0 ? radius : r == rings ? -radius : radius * std::cos(th);
    for (int s = 0; s < segments; ++s) {
      const float ph = 2.0f * float(M_PI) * s / segments;
      m.positions.emplace_back(ring * std::cos(ph), ring * std::sin(ph), z);
    }
  }
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const int a = r * segments + s, b = r * segments + (s + 1) % segments;
      const int c = (r + 1) * segments + s, d = (r + 1) * segments + (s + 1) % segments;
      m.triangles.emplace_back(a, c, b);
      m.triangles.emplace_back(b, c, d);
    }
  return m;
}

}  // namespace vklabel::synth
