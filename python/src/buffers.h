#pragma once
// Arrays between Python and the library without a numpy dependency: inputs and outputs are any
// object with the buffer protocol (numpy arrays, array.array, bytearray, memoryview), checked for
// type, size and layout with errors that name the argument; results the library makes are
// OwnedArray, which numpy.asarray() views without a copy.
#include <pybind11/pybind11.h>

#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <vector>

namespace vklabel::python {

namespace py = pybind11;

// A C-contiguous array owned by C++, exposed through the buffer protocol.
struct OwnedArray {
  std::vector<std::byte> bytes;
  std::string format;  // struct-module code: "B", "H", "I", "f", "d"
  size_t itemsize = 0;
  std::vector<py::ssize_t> shape;

  template <typename T>
  static OwnedArray make(std::vector<py::ssize_t> shape);
  template <typename T>
  T* data() { return reinterpret_cast<T*>(bytes.data()); }
  size_t count() const;
  py::buffer_info info();
};

// The struct-module format code of T ("H" for uint16_t...).
template <typename T>
std::string formatOf() {
  return py::format_descriptor<T>::format();
}

template <typename T>
OwnedArray OwnedArray::make(std::vector<py::ssize_t> shape) {
  OwnedArray a;
  a.format = formatOf<T>();
  a.itemsize = sizeof(T);
  a.shape = std::move(shape);
  a.bytes.resize(a.count() * sizeof(T));
  return a;
}

// The C-contiguous data of `buffer` as T with `count` values; throws ValueError naming `what` when
// the type, size, layout or (writable) read-only-ness is wrong. The pointer lives as long as the
// buffer object.
void* checkedData(py::buffer& buffer, const std::string& what, const std::string& format, size_t itemsize,
                  size_t count, bool writable, py::buffer_info* keep);
template <typename T>
T* checked(py::buffer& buffer, const std::string& what, size_t count, bool writable, py::buffer_info* keep) {
  return static_cast<T*>(checkedData(buffer, what, formatOf<T>(), sizeof(T), count, writable, keep));
}

// Poses as float64 (N, 4, 4), (4, 4) or flat 16 N, row-major; each must be rigid (the error names
// `what` and the index).
std::vector<Eigen::Isometry3d> posesFrom(py::buffer buffer, const std::string& what);
Eigen::Isometry3d poseFrom(py::buffer buffer, const std::string& what);
OwnedArray posesArray(const std::vector<Eigen::Isometry3d>& poses);  // float64 (N, 4, 4)


}  // namespace vklabel::python
