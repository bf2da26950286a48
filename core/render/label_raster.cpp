// The label renderer's compute rasteriser (LabelRaster::Compute, for CPU devices): per batch, the
// clusters each object may show and the rows to clear, then one dispatch per object.
#include <algorithm>

#include "core/render/detail/label_renderer_impl.h"
#include "core/render/layout.h"

namespace vklabel::render {

namespace L = render::layout;
using namespace detail;

void LabelRenderer::Impl::prepareRaster(const gpu::Context& ctx, const LabelRendererConfig& c, detail::LabelSlot& s,
                                        size_t batch_pixels) {
  const uint32_t frames = s.frames, nobj = uint32_t(s.items.size());
  const size_t label_count = s.labels.size();
  ensure(ctx, s.labels, batch_pixels * 2);  // a uint64 key per pixel
  if (s.labels.size() != label_count) s.dirty_rows.clear();
  s.dirty_rows.resize(std::max<size_t>(s.dirty_rows.size(), frames), {0u, image_h - 1});
  clear_rows.assign(s.dirty_rows.begin(), s.dirty_rows.begin() + frames);
  for (uint32_t f = 0; f < frames; ++f) {
    uint32_t r0 = image_h, r1 = 0;  // rows the objects' projected boxes cover
    for (uint32_t k = 0; k < nobj; ++k) {
      const Eigen::Vector4i r = projectedRect(meshes[s.items[k].mesh], s.T_co[size_t(f) * nobj + k], c.intrinsics,
                                              0, 0, int(image_w), int(image_h), c.near_m);
      r0 = std::min(r0, uint32_t(r[1])), r1 = std::max(r1, uint32_t(r[3]));
    }
    s.dirty_rows[f] = {r0, r1};
  }
  if (nobj == 0) return;
  std::vector<float>& poses = raster_poses;
  poses.resize(s.T_co.size() * 12);
  for (size_t o = 0; o < s.T_co.size(); ++o) {
    // Steps to metres, then object to camera.
    const Eigen::Matrix<float, 3, 4, Eigen::RowMajor> T =
        (s.T_co[o].matrix() * meshes[s.items[o % nobj].mesh].steps_to_object).topRows<3>().cast<float>();
    std::copy(T.data(), T.data() + 12, poses.begin() + ptrdiff_t(o * 12));
  }
  ensure(ctx, s.poses, poses.size());
  s.poses.upload(poses);
  std::vector<uint32_t>& work = raster_work;
  std::vector<uint32_t>& cut = raster_cut;
  work.clear();
  s.work_first.assign(nobj, 0);
  s.work_count.assign(nobj, 0);
  s.work_cut.assign(nobj, 0);
  for (uint32_t k = 0; k < nobj; ++k) {
    const GpuMesh& mesh = meshes[s.items[k].mesh];
    s.work_first[k] = uint32_t(work.size());
    cut.clear();
    for (uint32_t f = 0; f < frames; ++f)
      for (uint32_t cl = 0; cl < mesh.clusters.size(); ++cl) {
        const auto seen =
            detail::clusterView(mesh.clusters[cl], s.T_co[size_t(f) * nobj + k], c.intrinsics, c.near_m, mesh.cull);
        if (seen != detail::ClusterView::Hidden)
          (seen == detail::ClusterView::InFront ? work : cut).push_back(cl | f << 22);
      }
    s.work_count[k] = uint32_t(work.size()) - s.work_first[k];
    s.work_cut[k] = uint32_t(cut.size());
    work.insert(work.end(), cut.begin(), cut.end());
  }
  ensure(ctx, s.work, std::max<size_t>(work.size(), 1));
  if (!work.empty()) s.work.upload(work);
}

void LabelRenderer::Impl::recordRaster(VkCommandBuffer cmd, detail::LabelSlot& s, const LabelRendererConfig& c,
                                       const std::vector<uint32_t>& ids) {
  const uint32_t frames = s.frames, nobj = uint32_t(s.items.size());
  const Intrinsics& K = c.intrinsics;
  gpu::GpuTimer& timer = s.timer;
  const VkDeviceSize row_bytes = VkDeviceSize(image_w) * sizeof(uint64_t);
  timer.mark(cmd, LabelRenderer::kClear);  // nothing to upload: the keys are written in host memory
  for (uint32_t f = 0; f < frames; ++f)
    if (const auto& rows = clear_rows[f]; rows[0] <= rows[1])
      vkCmdFillBuffer(cmd, s.labels.handle(), (VkDeviceSize(f) * image_h + rows[0]) * row_bytes,
                      VkDeviceSize(rows[1] - rows[0] + 1) * row_bytes, ~0u);
  gpu::computeBarrier(cmd);
  timer.mark(cmd, LabelRenderer::kDraw);
  for (uint32_t k = 0; k < nobj; ++k) {
    const GpuMesh& mesh = meshes[s.items[k].mesh];
    L::LabelRasterParams p{float(K.fx),       float(K.fy),       float(K.cx), float(K.cy),
                           float(1.0 / K.fx), float(1.0 / K.fy), image_w,     image_h,
                           c.near_m,          k,                 nobj,        ids[k],
                           mesh.triangles,    mesh.cull ? 1u : 0u, s.work_first[k]};
    if (s.work_count[k]) raster->dispatch(cmd, {mesh.packed, s.poses, s.work, s.labels}, p, s.work_count[k]);
    p.work_first += s.work_count[k];
    if (s.work_cut[k]) raster_clip->dispatch(cmd, {mesh.packed, s.poses, s.work, s.labels}, p, s.work_cut[k]);
  }
  gpu::computeBarrier(cmd);  // host reads
  for (uint32_t mark = LabelRenderer::kFinish; mark <= LabelRenderer::kStages; ++mark) timer.mark(cmd, mark);
}

}  // namespace vklabel::render
