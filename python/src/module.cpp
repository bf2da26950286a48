// vklabel._core: the compiled part of the Python package (docs/python.md). Thin over the library:
// each binding calls one library stage or job; the package's .py files shape the results.
#include "core/types/error.h"
#include "python/src/bindings.h"

PYBIND11_MODULE(_core, m) {
  m.doc() = "vklabel's library: devices, scenes, the label renderer, the fuse / mesh / render jobs";
  // Bad input (a file, frame or option that is wrong) raises vklabel.Error with the library's message.
  pybind11::register_exception<vklabel::Error>(m, "Error", PyExc_RuntimeError);
  vklabel::python::bindBuffers(m);
  vklabel::python::bindRender(m);
  vklabel::python::bindLabelJob(m);
  vklabel::python::bindImages(m);
}
