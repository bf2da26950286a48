// vklabel._jobs: the fuse and mesh jobs, run as `vklabel fuse` and `vklabel mesh` run them, with a
// Python progress callback. The GIL is released while a job runs; a KeyboardInterrupt or an
// exception from the callback stops the job, which writes what it has so far (as on the CLI's
// Ctrl-C), and is then raised. A module of its own, so vklabel._core does not link fusion and TSDF;
// it takes the Device of vklabel._core.
#include <pybind11/stl.h>

#include "core/fusion/fuse_job.h"
#include "core/render/label_job.h"
#include "core/tsdf/mesh_job.h"
#include "python/src/progress.h"

namespace vklabel::python {

namespace {

class FuseProgress : public fusion::FuseObserver {
 public:
  explicit FuseProgress(PythonProgress& progress) : progress_(progress) {}
  bool frameDone(const fusion::FrameResult&, int done, int total) override { return progress_(done, total); }

 private:
  PythonProgress& progress_;
};

class MeshProgress : public tsdf::MeshObserver {
 public:
  explicit MeshProgress(PythonProgress& progress) : progress_(progress) {}
  bool frameDone(int done, int total) override { return progress_(done, total); }

 private:
  PythonProgress& progress_;
};

py::dict fuse(const gpu::Context& ctx, const std::string& log, const std::string& scene, const std::string& library,
              int start, int frames, int downsample, py::object progress) {
  fusion::FuseJobOptions o;
  o.log = log, o.scene = scene, o.library = library, o.start = start, o.frames = frames, o.downsample = downsample;
  if (downsample < 1) throw py::value_error("downsample must be at least 1");
  PythonProgress p(std::move(progress));
  FuseProgress observer(p);
  const fusion::FuseResult r = runWithoutGil(p, [&] { return fusion::fuseLog(ctx, o, &observer); });
  py::dict d;
  d["frames"] = r.frames, d["fused"] = r.fused, d["log_frames"] = r.log_frames, d["lost"] = r.lost;
  d["loops"] = r.loops, d["surfels"] = r.surfels, d["stopped"] = r.stopped;
  return d;
}

py::dict meshScene(const gpu::Context& ctx, const std::string& scene, const std::string& out,
                   const std::string& frames, double voxel_m, double truncation_m, uint32_t max_blocks,
                   py::object progress) {
  tsdf::MeshJobOptions o;
  o.scene = scene, o.out = out;
  if (!frames.empty()) render::parseFrameRange(frames, &o.first_frame, &o.end_frame);
  o.config.voxel_m = voxel_m, o.config.truncation_m = truncation_m, o.config.max_blocks = max_blocks;
  PythonProgress p(std::move(progress));
  MeshProgress observer(p);
  const tsdf::MeshResult r = runWithoutGil(p, [&] { return tsdf::meshScene(ctx, o, &observer); });
  py::dict d;
  d["out"] = r.out, d["frames"] = r.frames, d["unposed"] = r.unposed, d["stopped"] = r.stopped;
  d["vertices"] = r.mesh.positions.size(), d["triangles"] = r.mesh.triangles.size();
  return d;
}

}  // namespace

}  // namespace vklabel::python

PYBIND11_MODULE(_jobs, m) {
  namespace py = pybind11;
  using namespace vklabel;
  using namespace vklabel::python;
  py::module_::import("vklabel._core");  // the Device type and vklabel.Error
  m.doc() = "vklabel's fuse and mesh jobs";
  m.def("fuse", &fuse, py::arg("device"), py::arg("log"), py::arg("scene"), py::arg("library") = "",
        py::arg("start") = 0, py::arg("frames") = -1, py::arg("downsample") = 1, py::arg("progress") = py::none());
  const tsdf::TsdfConfig mesh_defaults;
  m.def("mesh", &meshScene, py::arg("device"), py::arg("scene"), py::arg("out") = "", py::arg("frames") = "",
        py::arg("voxel_m") = mesh_defaults.voxel_m, py::arg("truncation_m") = mesh_defaults.truncation_m,
        py::arg("max_blocks") = mesh_defaults.max_blocks, py::arg("progress") = py::none());
}
