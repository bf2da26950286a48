#include "python/src/buffers.h"

#include <pybind11/stl.h>

#include "python/src/bindings.h"

#include <sstream>

#include "core/scene/scene.h"

namespace vklabel::python {

size_t OwnedArray::count() const {
  size_t n = 1;
  for (auto s : shape) n *= size_t(s);
  return n;
}

py::buffer_info OwnedArray::info() {
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t stride = py::ssize_t(itemsize);
  for (size_t i = shape.size(); i-- > 0;) {
    strides[i] = stride;
    stride *= shape[i];
  }
  return py::buffer_info(bytes.data(), py::ssize_t(itemsize), format, py::ssize_t(shape.size()), shape, strides);
}

namespace {

// "<H", "=H" and "@H" are "H" on a little-endian machine; numpy's "l"/"q" are one type here.
std::string plainFormat(std::string f) {
  if (!f.empty() && (f[0] == '<' || f[0] == '=' || f[0] == '@')) f.erase(0, 1);
  return f;
}

bool cContiguous(const py::buffer_info& b) {
  py::ssize_t stride = b.itemsize;
  for (size_t i = b.shape.size(); i-- > 0;) {
    if (b.shape[i] != 1 && b.strides[i] != stride) return false;
    stride *= b.shape[i];
  }
  return true;
}

std::string shapeText(const py::buffer_info& b) {
  std::ostringstream s;
  s << "(";
  for (size_t i = 0; i < b.shape.size(); ++i) s << (i ? ", " : "") << b.shape[i];
  s << (b.shape.size() == 1 ? ",)" : ")");
  return s.str();
}

}  // namespace

void* checkedData(py::buffer& buffer, const std::string& what, const std::string& format, size_t itemsize,
                  size_t count, bool writable, py::buffer_info* keep) {
  *keep = buffer.request(writable);
  const py::buffer_info& b = *keep;
  if (size_t(b.itemsize) != itemsize || plainFormat(b.format) != format)
    throw py::value_error(what + ": expected items of type '" + format + "' (" + std::to_string(itemsize) +
                          " bytes), got '" + b.format + "' (" + std::to_string(b.itemsize) +
                          " bytes); e.g. numpy dtype " +
                          (format == "H" ? "uint16" : format == "f" ? "float32" : format == "d" ? "float64" : "uint8"));
  if (size_t(b.size) != count)
    throw py::value_error(what + ": expected " + std::to_string(count) + " values, got " + std::to_string(b.size) +
                          " (shape " + shapeText(b) + ")");
  if (!cContiguous(b)) throw py::value_error(what + ": must be C-contiguous (numpy.ascontiguousarray)");
  return b.ptr;
}

std::vector<Eigen::Isometry3d> posesFrom(py::buffer buffer, const std::string& what) {
  py::buffer_info keep = buffer.request();
  const bool shaped = (keep.ndim == 3 && keep.shape[1] == 4 && keep.shape[2] == 4) ||
                      (keep.ndim == 2 && keep.shape[0] == 4 && keep.shape[1] == 4) ||
                      (keep.ndim == 1 && keep.shape[0] % 16 == 0);
  if (!shaped)
    throw py::value_error(what + ": expected 4x4 matrices, shape (N, 4, 4) or (4, 4), got shape " + shapeText(keep));
  const size_t n = size_t(keep.size) / 16;
  const double* v = checked<double>(buffer, what, n * 16, false, &keep);
  std::vector<Eigen::Isometry3d> poses(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Matrix4d M = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v + 16 * i);
    if (!M.allFinite()) throw py::value_error(what + "[" + std::to_string(i) + "]: not finite");
    if (auto why = scene::rigidityProblem(M)) throw py::value_error(what + "[" + std::to_string(i) + "]: " + *why);
    poses[i].matrix() = M;
  }
  return poses;
}

Eigen::Isometry3d poseFrom(py::buffer buffer, const std::string& what) {
  auto poses = posesFrom(std::move(buffer), what);
  if (poses.size() != 1) throw py::value_error(what + ": expected one 4x4 matrix, got " + std::to_string(poses.size()));
  return poses[0];
}

OwnedArray posesArray(const std::vector<Eigen::Isometry3d>& poses) {
  OwnedArray a = OwnedArray::make<double>({py::ssize_t(poses.size()), 4, 4});
  for (size_t i = 0; i < poses.size(); ++i)
    Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(a.data<double>() + 16 * i) = poses[i].matrix();
  return a;
}

void bindBuffers(py::module_& m) {
  py::class_<OwnedArray>(m, "Array", py::buffer_protocol(),
                         "An array made by the library; numpy.asarray(a) views it without a copy.")
      .def_buffer(&OwnedArray::info)
      .def_property_readonly("shape", [](const OwnedArray& a) { return py::tuple(py::cast(a.shape)); })
      .def_property_readonly("format", [](const OwnedArray& a) { return a.format; })
      .def("__len__", [](const OwnedArray& a) { return a.shape.empty() ? 0 : a.shape[0]; });
  m.def(
      "empty",
      [](const std::string& format, std::vector<py::ssize_t> shape) {
        for (auto s : shape)
          if (s < 0) throw py::value_error("empty: negative dimension in the shape");
        if (format == "B") return OwnedArray::make<uint8_t>(std::move(shape));
        if (format == "H") return OwnedArray::make<uint16_t>(std::move(shape));
        if (format == "f") return OwnedArray::make<float>(std::move(shape));
        if (format == "d") return OwnedArray::make<double>(std::move(shape));
        throw py::value_error("empty: format '" + format + "' is not one of B, H, f, d");
      },
      py::arg("format"), py::arg("shape"),
      "A zeroed array of struct-module type B (uint8), H (uint16), f (float32) or d (float64), for render's "
      "out= buffers where numpy is not installed.");
}

}  // namespace vklabel::python
