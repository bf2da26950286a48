#include "gui/view_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/gpu/check.h"
#include "core/gpu/image.h"
#include "core/types/error.h"
#include "gui/shaders.h"

namespace vklabel::gui {

namespace layout = gui::layout;

bool ViewCamera::project(const Eigen::Vector3d& world, Eigen::Vector2d* pixel) const {
  const Eigen::Vector3d c = T_world_camera.inverse() * world;
  if (c.z() <= near_m) return false;
  *pixel = Eigen::Vector2d(K.fx * c.x() / c.z() + K.cx, K.fy * c.y() / c.z() + K.cy);
  return true;
}

Intrinsics viewIntrinsics(int width, int height, double vertical_fov_deg) {
  Intrinsics K;
  K.width = width;
  K.height = height;
  K.fx = K.fy = 0.5 * height / std::tan(0.5 * vertical_fov_deg * M_PI / 180.0);
  K.cx = 0.5 * (width - 1);
  K.cy = 0.5 * (height - 1);
  return K;
}

const char* colorModeName(ColorMode mode) {
  switch (mode) {
    case ColorMode::Color:
      return "rgb";
    case ColorMode::Normals:
      return "normals";
    case ColorMode::Confidence:
      return "confidence";
  }
  return "";
}

std::optional<ColorMode> colorModeByName(const std::string& name) {
  for (ColorMode m : {ColorMode::Color, ColorMode::Normals, ColorMode::Confidence})
    if (name == colorModeName(m)) return m;
  return std::nullopt;
}

Eigen::Vector3f confidenceColor(float c, float stable) {
  const auto mix = [](const Eigen::Vector3f& a, const Eigen::Vector3f& b, float t) { return a + t * (b - a); };
  if (c < stable) return mix({VKL_CONF_LOW}, {VKL_CONF_UNSTABLE}, std::max(c, 0.0f) / stable);
  return mix({VKL_CONF_STABLE}, {VKL_CONF_HIGH}, std::min((c - stable) / ((VKL_CONF_TOP - 1.0f) * stable), 1.0f));
}

layout::ViewSurfel makeSurfel(const Eigen::Vector3f& position, const Eigen::Vector3f& normal,
                              const Eigen::Vector3f& rgb, float radius_m, float confidence) {
  layout::ViewSurfel s{};
  s.px = position.x(), s.py = position.y(), s.pz = position.z(), s.radius = radius_m;
  s.nx = normal.x(), s.ny = normal.y(), s.nz = normal.z(), s.confidence = confidence;
  uint32_t packed = 255u << 24;
  for (int c = 0; c < 3; ++c) packed |= uint32_t(std::lround(std::clamp(rgb[c], 0.0f, 1.0f) * 255.0f)) << (8 * c);
  s.rgba = packed;
  return s;
}

namespace {

// Spreads the low 21 bits of x to every third bit (Morton codes).
uint64_t spreadBits(uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffff;
  x = (x | x << 16) & 0x1f0000ff0000ff;
  x = (x | x << 8) & 0x100f00f00f00f00f;
  x = (x | x << 4) & 0x10c30c30c30c30c3;
  x = (x | x << 2) & 0x1249249249249249;
  return x;
}

}  // namespace

void SceneGpu::setSurfels(const std::vector<layout::ViewSurfel>& surfels) {
  // In Morton (z-curve) order of their positions: surfels near in memory are near on screen, so
  // the splat pass's per-pixel atomics and the resolve pass's surfel reads stay in cache. The
  // order is the renderer's own; nothing outside it sees surfel indices.
  Eigen::AlignedBox3f box;
  for (const auto& s : surfels) box.extend(Eigen::Vector3f(s.px, s.py, s.pz));
  const Eigen::Vector3f scale = Eigen::Vector3f::Constant(float((1 << 21) - 1)).cwiseQuotient(
      box.sizes().cwiseMax(1e-6f));
  std::vector<std::pair<uint64_t, uint32_t>> order(surfels.size());
  for (size_t i = 0; i < surfels.size(); ++i) {
    const Eigen::Vector3f q = (Eigen::Vector3f(surfels[i].px, surfels[i].py, surfels[i].pz) - box.min()).cwiseProduct(scale);
    order[i] = {spreadBits(uint64_t(q.x())) | spreadBits(uint64_t(q.y())) << 1 | spreadBits(uint64_t(q.z())) << 2,
                uint32_t(i)};
  }
  std::sort(order.begin(), order.end());
  std::vector<layout::ViewSurfel> sorted(surfels.size());
  for (size_t i = 0; i < order.size(); ++i) sorted[i] = surfels[order[i].second];
  surfels_ = gpu::Buffer<layout::ViewSurfel>(ctx_, sorted.size());
  surfels_.upload(sorted);
  surfel_count_ = sorted.size();
}

uint32_t SceneGpu::addMesh(const Mesh& mesh) {
  VKL_CHECK(!mesh.empty() && mesh.normals.size() == mesh.positions.size())
      << "mesh '" << mesh.name << "': no triangles or no per-vertex normals";
  std::vector<float> v;
  v.reserve(mesh.positions.size() * 6);
  for (size_t i = 0; i < mesh.positions.size(); ++i)
    for (const Eigen::Vector3f* a : {&mesh.positions[i], &mesh.normals[i]}) v.insert(v.end(), a->data(), a->data() + 3);
  std::vector<uint32_t> idx;
  idx.reserve(mesh.triangles.size() * 3);
  for (const Eigen::Vector3i& t : mesh.triangles) idx.insert(idx.end(), {uint32_t(t[0]), uint32_t(t[1]), uint32_t(t[2])});
  meshes_.push_back({render::detail::uploadMeshBuffers(ctx_, v, idx)});
  return uint32_t(meshes_.size() - 1);
}

namespace {

constexpr VkFormat kColorFormat = VK_FORMAT_R8G8B8A8_UNORM;
constexpr VkFormat kPickFormat = VK_FORMAT_R32G32B32A32_SFLOAT;

gpu::ComputePipelineDesc splatDesc(const gpu::Context& ctx) {
  VKL_CHECK(ctx.info().int64_atomics)
      << "device '" << ctx.info().name
      << "' has no 64-bit buffer atomics (shaderInt64 and shaderBufferInt64Atomics), which the map view's "
         "splatting needs";
  gpu::ComputePipelineDesc d;
  d.shader = shaders::view_splat_comp;
  d.bindings = {gpu::BindingKind::TexelUvec4, gpu::BindingKind::StorageBuffer};
  d.push_constant_bytes = sizeof(layout::ViewMapParams);
  return d;
}

gpu::GraphicsPipelineDesc resolveDesc() {
  gpu::GraphicsPipelineDesc d;
  d.vertex_shader = shaders::view_resolve_vert;
  d.fragment_shader = shaders::view_resolve_frag;
  d.bindings = {gpu::BindingKind::TexelUvec4, gpu::BindingKind::TexelUint};
  d.push_constant_bytes = sizeof(layout::ViewMapParams);
  d.depth_test = true;  // gl_FragDepth: the meshes are depth-tested against the map
  return d;
}

gpu::GraphicsPipelineDesc meshDesc(bool transparent) {
  gpu::GraphicsPipelineDesc d;
  d.vertex_shader = shaders::view_mesh_vert;
  d.fragment_shader = shaders::view_mesh_frag;
  d.vertex_stride = 6 * sizeof(float);
  d.attributes = {{0, VK_FORMAT_R32G32B32_SFLOAT, 0}, {1, VK_FORMAT_R32G32B32_SFLOAT, 3 * sizeof(float)}};
  d.bindings = {gpu::BindingKind::StorageBuffer};
  d.push_constant_bytes = sizeof(layout::ViewDrawParams);
  d.depth_test = true;
  if (transparent) {
    // Blended colour only: the pick target keeps what lies behind, so a proposal can be
    // seen through and clicked through.
    d.blend = true;
    d.color_writes = 1u;
  }
  return d;
}

// Markers and lines: screen-space shapes from a buffer of world points, on top, colour only.
gpu::GraphicsPipelineDesc overlayDesc(const gpu::ShaderCode& vertex_shader, const gpu::ShaderCode& fragment_shader) {
  gpu::GraphicsPipelineDesc d;
  d.vertex_shader = vertex_shader;
  d.fragment_shader = fragment_shader;
  d.bindings = {gpu::BindingKind::StorageBuffer, gpu::BindingKind::StorageBuffer};
  d.push_constant_bytes = sizeof(layout::ViewDrawParams);
  d.color_writes = 1u;
  return d;
}

void toColumnMajor(const Eigen::Isometry3d& T, float out[16]) {
  const Eigen::Matrix4f M = T.matrix().cast<float>();
  std::memcpy(out, M.data(), 16 * sizeof(float));  // Eigen is column-major
}

// T_world_object stays the identity for the overlays (their points are in world); the mesh draws
// get theirs from render::detail::drawItems.
layout::ViewDrawParams drawParams(const Eigen::Vector4f& rgba, uint32_t pick_id, float size_px) {
  layout::ViewDrawParams p{};
  toColumnMajor(Eigen::Isometry3d::Identity(), p.T_world_object);
  p.r = rgba[0], p.g = rgba[1], p.b = rgba[2], p.a = rgba[3];
  p.pick_id = pick_id;
  p.size_px = size_px;
  return p;
}

}  // namespace

ViewRenderer::ViewRenderer(const gpu::Context& ctx, uint32_t width, uint32_t height)
    : ctx_(ctx),
      target_(ctx, width, height, {kColorFormat, kPickFormat}, VK_FORMAT_D32_SFLOAT),
      splat_(ctx, splatDesc(ctx)),
      resolve_(ctx, target_, resolveDesc()),
      meshes_(ctx, target_, meshDesc(false)),
      transparent_(ctx, target_, meshDesc(true)),
      markers_(ctx, target_, overlayDesc(shaders::view_marker_vert, shaders::view_marker_frag)),
      lines_(ctx, target_, overlayDesc(shaders::view_line_vert, shaders::view_line_frag)),
      params_(ctx, 1, 0, gpu::Memory::HostVisible),
      nearest_(ctx, size_t(width) * height),
      timer_(ctx, 4) {}

ViewRenderer::~ViewRenderer() = default;

void ViewRenderer::render(const SceneGpu& scene, const ViewCamera& camera, const ViewContent& content) {
  VKL_CHECK(camera.K.width == int(width()) && camera.K.height == int(height()))
      << "view camera " << camera.K.width << "x" << camera.K.height << " for a " << width() << "x" << height()
      << " view";
  layout::ViewParams vp{};
  toColumnMajor(camera.T_world_camera.inverse(), vp.T_camera_world);
  vp.fx = float(camera.K.fx), vp.fy = float(camera.K.fy), vp.cx = float(camera.K.cx), vp.cy = float(camera.K.cy);
  vp.width = float(width()), vp.height = float(height());
  vp.near_m = float(camera.near_m), vp.far_m = float(camera.far_m);
  vp.mode = uint32_t(content.mode);
  VKL_CHECK(content.stable_confidence > 0) << "stable confidence " << content.stable_confidence << " is not positive";
  vp.stable_confidence = content.stable_confidence;
  params_.upload(std::span<const layout::ViewParams>(&vp, 1));
  const layout::ViewMapParams map_params{vp, uint32_t(scene.surfel_count_), kMaxSplatRadiusPx};

  // The points of every line and marker set in one buffer (vec4 each); each set draws its range.
  // Lines first: two points per segment, so every line set starts at an even point.
  std::vector<float> points;
  const auto append = [&](const std::vector<Eigen::Vector3d>& set) {
    const uint32_t first = uint32_t(points.size() / 4);
    for (const Eigen::Vector3d& p : set) points.insert(points.end(), {float(p.x()), float(p.y()), float(p.z()), 0.0f});
    return first;
  };
  std::vector<uint32_t> line_first, marker_first;
  for (const Lines& l : content.lines) {
    VKL_CHECK(l.points.size() % 2 == 0) << "a line set of " << l.points.size() << " points (two per segment)";
    line_first.push_back(append(l.points));
  }
  for (const Markers& m : content.markers) marker_first.push_back(append(m.points));
  // render() waits for the GPU before returning, so the buffer is free to refill.
  if (points_.size() < std::max<size_t>(points.size(), 4))
    points_ = gpu::Buffer<float>(ctx_, std::max<size_t>(points.size(), 256), 0, gpu::Memory::HostVisible);
  if (!points.empty()) points_.upload(points);

  for (const MeshDraw& m : content.meshes)
    VKL_CHECK(m.mesh < scene.meshes_.size()) << "mesh draw of mesh " << m.mesh << " of " << scene.meshes_.size();
  mesh_draws_ = content.meshes.size();
  // The opaque meshes [0], then the semi-transparent ones [1] over them; a draw's pick id is of its
  // index in content.meshes.
  std::vector<MeshDraw> draws[2];
  std::vector<Eigen::Isometry3d> T_world_object[2];
  std::vector<uint32_t> pick_ids[2];
  for (size_t k = 0; k < content.meshes.size(); ++k) {
    const MeshDraw& m = content.meshes[k];
    const int t = m.rgba[3] < 1.0f ? 1 : 0;
    draws[t].push_back(m);
    T_world_object[t].push_back(m.T_world_object);
    pick_ids[t].push_back(uint32_t(VKL_PICK_MESH0 + k));
  }
  ctx_.submitAndWait(
      [&](VkCommandBuffer cmd) {
        timer_.reset(cmd);
        timer_.mark(cmd, 0);
        const bool map = content.show_map && scene.surfel_count_ > 0;
        if (map) {
          nearest_.recordFill(cmd, 0xffffffffu);  // no surfel, farthest depth
          gpu::computeBarrier(cmd);
          splat_.dispatch(cmd, {scene.surfels_, nearest_}, map_params, gpu::divUp(uint32_t(scene.surfel_count_), 256));
        }
        timer_.mark(cmd, 1);
        // Alpha 0: the pick target is cleared with the same values, and w = 0 is VKL_PICK_NONE.
        const float clear[4] = {content.background.x(), content.background.y(), content.background.z(), 0.0f};
        target_.begin(cmd, clear);
        if (map) {
          resolve_.bind(cmd, {scene.surfels_, nearest_});
          resolve_.pushConstants(cmd, map_params);
          vkCmdDraw(cmd, 3, 1, 0, 0);
        }
        timer_.mark(cmd, 2);
        for (int t : {0, 1}) {
          if (draws[t].empty()) continue;
          const gpu::GraphicsPipeline& pipe = t ? transparent_ : meshes_;
          pipe.bind(cmd, {params_});
          render::detail::drawItems(cmd, pipe, draws[t], scene.meshes_, T_world_object[t],
                                    &layout::ViewDrawParams::T_world_object, [&](size_t k, const auto&) {
                                      return drawParams(draws[t][k].rgba, pick_ids[t][k], 0.0f);
                                    });
        }
        // Six vertices per shape: a line's vertex i is of segment i / 6, a marker's of point i / 6.
        const auto overlay = [&](const gpu::GraphicsPipeline& pipe, const Eigen::Vector3f& rgb, float size_px,
                                 uint32_t shapes, uint32_t first_shape) {
          if (!shapes) return;
          pipe.bind(cmd, {params_, points_});
          const Eigen::Vector4f rgba(rgb.x(), rgb.y(), rgb.z(), 1.0f);
          pipe.pushConstants(cmd, drawParams(rgba, 0, size_px));
          vkCmdDraw(cmd, 6 * shapes, 1, 6 * first_shape, 0);
        };
        for (size_t k = 0; k < content.lines.size(); ++k) {
          const Lines& l = content.lines[k];
          overlay(lines_, l.rgb, l.width_px, uint32_t(l.points.size() / 2), line_first[k] / 2);
        }
        for (size_t k = 0; k < content.markers.size(); ++k) {
          const Markers& m = content.markers[k];
          overlay(markers_, m.rgb, m.radius_px, uint32_t(m.points.size()), marker_first[k]);
        }
        target_.end(cmd);
        timer_.mark(cmd, 3);
      },
      "view");
  if (timer_.supported()) {
    const std::vector<uint64_t> t = timer_.read(4);
    stage_times_ = {timer_.elapsedMs(t, 0, 1), timer_.elapsedMs(t, 1, 2), timer_.elapsedMs(t, 2, 3)};
  }
}

ImageRgb8 ViewRenderer::readColor() const {
  const std::vector<uint8_t> rgba = target_.color(0).download();
  ImageRgb8 out(int(width()), int(height()), 0);
  for (size_t i = 0; i < out.pixels(); ++i)
    for (int c = 0; c < 3; ++c) out.data[i * 3 + c] = rgba[i * 4 + c];
  return out;
}

Pick ViewRenderer::pick(int u, int v) const {
  Pick p;
  if (u < 0 || v < 0 || u >= int(width()) || v >= int(height())) return p;
  gpu::RawBuffer texel(ctx_, 16, 0, true);
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageOffset = {u, v, 0};
    region.imageExtent = {1, 1, 1};
    // The pick image rests in GENERAL (gpu::Image2D); the copy reads it in TRANSFER_SRC.
    const VkImage image = target_.color(1).handle();
    gpu::recordLayoutTransition(cmd, image, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
    vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, texel.handle(), 1, &region);
    gpu::recordLayoutTransition(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_GENERAL);
  });
  float value[4];
  texel.downloadBytes(value, sizeof(value));
  const int id = int(std::lround(value[3]));
  if (id == VKL_PICK_NONE) return p;
  p.hit = true;
  p.point = Eigen::Vector3d(value[0], value[1], value[2]);
  p.mesh = id == VKL_PICK_MAP ? -1 : id - VKL_PICK_MESH0;
  VKL_CHECK(p.mesh < int(mesh_draws_)) << "pick id " << id << " of " << mesh_draws_ << " mesh draws";
  return p;
}

}  // namespace vklabel::gui
