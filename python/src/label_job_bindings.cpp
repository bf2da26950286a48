// vklabel._core: the label job (`vklabel render`: LabelFusion, BOP, COCO exports of a scene) with a
// Python progress callback, without the GIL while it runs. A KeyboardInterrupt or an exception
// from the callback stops it after the frames written so far (a re-run writes the rest), then is
// raised.
#include <pybind11/stl.h>

#include "core/render/label_job.h"
#include "python/src/bindings.h"
#include "python/src/progress.h"

namespace vklabel::python {

namespace {

struct Stopped {};  // unwinds the label job, which has no stop request of its own

py::dict renderLabels(const gpu::Context& ctx, const std::string& scene, const std::string& formats,
                      const std::string& frames, const std::string& out, uint32_t batch, unsigned jobs,
                      double delta_m, const std::string& pixel_centre, py::object progress, py::object warning) {
  render::LabelJobOptions o;
  o.scene = scene, o.out_dir = out, o.batch = batch, o.jobs = jobs, o.visibility_delta_m = delta_m;
  o.formats = exporters::parseFormats(formats);
  if (pixel_centre != "integer" && pixel_centre != "half")
    throw py::value_error("pixel_centre '" + pixel_centre + "': expected 'integer' or 'half'");
  o.pixel_centre = pixel_centre == "half" ? render::PixelCentre::Half : render::PixelCentre::Integer;
  if (!frames.empty()) render::parseFrameRange(frames, &o.first_frame, &o.end_frame);
  PythonProgress p(std::move(progress));
  std::vector<std::string> warnings;
  render::LabelJobObserver observer;
  observer.warning = [&](const std::string& w) { warnings.push_back(w); };
  observer.start = [&](const render::LabelJobProgress& s) {
    if (!p(s.done, s.todo)) throw Stopped{};
  };
  observer.progress = observer.start;
  const render::LabelJobResult r = runWithoutGil(p, [&] {
    try {
      return render::runLabelJob(ctx, o, observer);
    } catch (const Stopped&) {
      return render::LabelJobResult{};
    }
  });
  for (const auto& w : warnings)
    if (!warning.is_none()) warning(w);
  py::dict d;
  d["out_dir"] = r.out_dir, d["device"] = r.device, d["frames_in_range"] = r.frames_in_range;
  d["rendered"] = r.rendered, d["skipped"] = r.skipped, d["seconds"] = r.seconds, d["gpu_ms"] = r.gpu_ms;
  return d;
}

}  // namespace

void bindLabelJob(py::module_& m) {
  const render::LabelJobOptions render_defaults;
  m.def("render_labels", &renderLabels, py::arg("device"), py::arg("scene"), py::arg("formats") = "labelfusion,bop,coco",
        py::arg("frames") = "", py::arg("out") = "", py::arg("batch") = render_defaults.batch, py::arg("jobs") = 0,
        py::arg("visibility_delta_m") = render_defaults.visibility_delta_m, py::arg("pixel_centre") = "integer",
        py::arg("progress") = py::none(), py::arg("warning") = py::none());
}

}  // namespace vklabel::python
