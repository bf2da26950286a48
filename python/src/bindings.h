#pragma once
// The parts of vklabel._core, one function per source file (module.cpp calls them in order).
#include <pybind11/pybind11.h>

namespace vklabel::python {

namespace py = pybind11;

void bindBuffers(py::module_& m);  // buffers.cpp: Array, empty()
void bindRender(py::module_& m);   // render_bindings.cpp: Device, SceneData, load_scene, Renderer
void bindLabelJob(py::module_& m);  // label_job_bindings.cpp: render_labels
void bindImages(py::module_& m);   // image_bindings.cpp: PNG / JPEG readers for datasets

}  // namespace vklabel::python
