#include "core/render/shaded_renderer.h"

#include <algorithm>
#include <cstring>

#include "core/gpu/buffer.h"
#include "core/gpu/graphics.h"
#include "core/render/draw_items.h"
#include "core/render/layout.h"
#include "core/render/shaders.h"

namespace vklabel::render {

namespace L = render::layout;

namespace {

// Textures are box-filtered down to at most this size: a synthetic frame never shows an object
// at more texels than this, and the texture buffer must stay under maxStorageBufferRange.
constexpr int kMaxTextureSize = 1024;

ImageRgb8 downsampleTexture(const ImageRgb8& t) {
  int f = 1;
  while (t.width / f > kMaxTextureSize || t.height / f > kMaxTextureSize) f *= 2;
  if (f == 1) return t;
  ImageRgb8 out(t.width / f, t.height / f);
  for (int v = 0; v < out.height; ++v)
    for (int u = 0; u < out.width; ++u)
      for (int c = 0; c < 3; ++c) {
        uint32_t sum = 0;
        for (int dv = 0; dv < f; ++dv)
          for (int du = 0; du < f; ++du) sum += t.at(u * f + du, v * f + dv, c);
        out.at(u, v, c) = uint8_t(sum / uint32_t(f * f));
      }
  return out;
}

struct GpuShadedMesh {
  detail::MeshBuffers buffers;
  uint32_t texture_offset = 0, texture_width = 0, texture_height = 0;
  bool vertex_colors = false;
  Eigen::Vector3f diffuse;
};
}  // namespace

struct ShadedRenderer::Impl {
  gpu::RenderTarget target;
  gpu::GraphicsPipeline pipeline;
  std::vector<GpuShadedMesh> meshes;
  std::vector<uint32_t> texels;  // all textures, RGBA8 packed
  gpu::Buffer<uint32_t> texture_buffer;
  bool texture_dirty = true;

  Impl(const gpu::Context& ctx, const Intrinsics& K)
      : target(ctx, uint32_t(K.width), uint32_t(K.height),
               {VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_R32_SFLOAT, VK_FORMAT_R32_UINT}, VK_FORMAT_D32_SFLOAT),
        pipeline(ctx, target,
                 {.vertex_shader = shaders::shaded_vert,
                  .fragment_shader = shaders::shaded_frag,
                  .vertex_stride = VKL_SHADED_VERTEX_FLOATS * sizeof(float),
                  .attributes = {{0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                                 {1, VK_FORMAT_R32G32B32_SFLOAT, 3 * sizeof(float)},
                                 {2, VK_FORMAT_R32G32_SFLOAT, 6 * sizeof(float)},
                                 {3, VK_FORMAT_R32G32B32_SFLOAT, 8 * sizeof(float)}},
                  .bindings = {gpu::BindingKind::StorageBuffer},
                  .push_constant_bytes = sizeof(L::ShadedDrawParams),
                  .depth_test = true}) {}
};

ShadedRenderer::ShadedRenderer(const gpu::Context& ctx, const Intrinsics& K, float near_m)
    : ctx_(ctx), K_(K), near_(near_m), impl_(std::make_unique<Impl>(ctx, K)) {}

ShadedRenderer::~ShadedRenderer() = default;

uint32_t ShadedRenderer::addMesh(const Mesh& mesh) {
  VKL_CHECK(!mesh.triangles.empty()) << "mesh '" << mesh.name << "' has no triangles";
  const size_t n = mesh.positions.size();
  const bool has_uv = mesh.uvs.size() == n && !mesh.texture.empty();
  const bool has_normals = mesh.normals.size() == n;
  const bool has_colors = mesh.colors.size() == n;
  std::vector<float> v;
  v.reserve(n * VKL_SHADED_VERTEX_FLOATS);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = mesh.positions[i];
    const Eigen::Vector3f nn = has_normals ? mesh.normals[i] : Eigen::Vector3f(0, 0, 1);
    const Eigen::Vector2f uv = has_uv ? mesh.uvs[i] : Eigen::Vector2f(0, 0);
    const Eigen::Vector3f c = has_colors ? mesh.colors[i] : mesh.diffuse;
    v.insert(v.end(), {p.x(), p.y(), p.z(), nn.x(), nn.y(), nn.z(), uv.x(), uv.y(), c.x(), c.y(), c.z()});
  }
  std::vector<uint32_t> idx;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k)
      VKL_CHECK(t[k] >= 0 && size_t(t[k]) < n) << "mesh '" << mesh.name << "': triangle index out of range";
    idx.insert(idx.end(), {uint32_t(t[0]), uint32_t(t[1]), uint32_t(t[2])});
  }
  GpuShadedMesh g;
  g.buffers.vertices = gpu::Buffer<float>(ctx_, v.size(), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  g.buffers.vertices.upload(v);
  g.buffers.indices = gpu::Buffer<uint32_t>(ctx_, idx.size(), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  g.buffers.indices.upload(idx);
  g.buffers.index_count = uint32_t(idx.size());
  g.vertex_colors = has_colors;
  g.diffuse = mesh.diffuse;
  if (has_uv) {
    const ImageRgb8 tex = downsampleTexture(mesh.texture);
    VKL_CHECK((impl_->texels.size() + tex.pixels()) * 4 <= ctx_.limits().maxStorageBufferRange)
        << "shaded renderer: textures exceed the device's storage buffer range ("
        << ctx_.limits().maxStorageBufferRange << " bytes) at mesh '" << mesh.name << "'";
    g.texture_offset = uint32_t(impl_->texels.size());
    g.texture_width = uint32_t(tex.width);
    g.texture_height = uint32_t(tex.height);
    for (size_t i = 0; i < tex.pixels(); ++i) {
      const uint8_t* px = tex.data.data() + i * 3;
      impl_->texels.push_back(uint32_t(px[0]) | (uint32_t(px[1]) << 8) | (uint32_t(px[2]) << 16) | 0xff000000u);
    }
    impl_->texture_dirty = true;
  }
  impl_->meshes.push_back(std::move(g));
  return uint32_t(impl_->meshes.size() - 1);
}

ShadedFrame ShadedRenderer::render(const Eigen::Isometry3d& T_world_camera, const std::vector<ShadedItem>& items,
                                   const Eigen::Vector3d& light_world) {
  Impl& m = *impl_;
  if (m.texture_dirty) {
    m.texture_buffer = gpu::Buffer<uint32_t>(ctx_, std::max<size_t>(m.texels.size(), 1));
    if (!m.texels.empty()) m.texture_buffer.upload(m.texels);
    m.texture_dirty = false;
  }
  for (const auto& it : items) VKL_CHECK(it.mesh < m.meshes.size()) << "shaded renderer: unknown mesh " << it.mesh;
  const Eigen::Isometry3d T_cw = T_world_camera.inverse();
  const Eigen::Vector3f light = (T_cw.linear() * light_world.normalized()).cast<float>();
  std::vector<Eigen::Isometry3d> T_co;
  for (const auto& it : items) T_co.push_back(T_cw * it.T_world_object);
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    const float clear[4] = {0, 0, 0, 0};
    m.target.begin(cmd, clear);
    m.pipeline.bind(cmd, {m.texture_buffer});
    detail::drawItems(cmd, m.pipeline, items, m.meshes, T_co, [&](size_t k, const GpuShadedMesh& g) {
      L::ShadedDrawParams p{};
      p.fx = float(K_.fx), p.fy = float(K_.fy), p.cx = float(K_.cx), p.cy = float(K_.cy);
      p.width = uint32_t(K_.width), p.height = uint32_t(K_.height);
      p.texture_offset = g.texture_offset, p.texture_width = g.texture_width, p.texture_height = g.texture_height;
      p.instance_id = items[k].instance_id;
      p.use_vertex_color = g.vertex_colors ? 1u : 0u;
      p.near_m = near_;
      auto byte = [](float x) { return uint32_t(std::clamp(x, 0.0f, 1.0f) * 255.0f + 0.5f); };
      p.diffuse_rgba8 = byte(g.diffuse.x()) | (byte(g.diffuse.y()) << 8) | (byte(g.diffuse.z()) << 16) | 0xff000000u;
      p.light_x = light.x(), p.light_y = light.y(), p.light_z = light.z();
      return p;
    });
    m.target.end(cmd);
  });
  const int w = K_.width, h = K_.height;
  const auto color = m.target.color(0).download();
  const auto depth = m.target.color(1).download();
  const auto ids = m.target.color(2).download();
  ShadedFrame f;
  f.rgb = ImageRgb8(w, h);
  f.albedo = ImageGray8(w, h);
  f.depth = ImageF32(w, h);
  f.ids = ImageU16(w, h);
  std::memcpy(f.depth.data.data(), depth.data(), depth.size());
  for (size_t i = 0; i < f.rgb.pixels(); ++i) {
    for (int c = 0; c < 3; ++c) f.rgb.data[i * 3 + c] = color[i * 4 + c];
    f.albedo.data[i] = color[i * 4 + 3];
    uint32_t id;
    std::memcpy(&id, ids.data() + i * 4, 4);
    f.ids.data[i] = uint16_t(id);
  }
  return f;
}

}  // namespace vklabel::render
