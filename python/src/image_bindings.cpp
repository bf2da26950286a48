// vklabel._core: the image readers the dataset classes use (libpng, libjpeg-turbo), so reading
// an exported dataset needs no imaging package.
#include <algorithm>

#include "core/io/image_io.h"
#include "python/src/bindings.h"
#include "python/src/buffers.h"

namespace vklabel::python {

namespace {

template <typename T, int C>
OwnedArray arrayOf(const Image<T, C>& img) {
  std::vector<py::ssize_t> shape = {img.height, img.width};
  if (C > 1) shape.push_back(C);
  OwnedArray a = OwnedArray::make<T>(shape);
  std::copy(img.data.begin(), img.data.end(), a.data<T>());
  return a;
}

template <typename Read>
OwnedArray readWithoutGil(Read read) {
  py::gil_scoped_release release;
  return arrayOf(read());
}

}  // namespace

void bindImages(py::module_& m) {
  m.def("read_png_u16", [](const std::string& p) { return readWithoutGil([&] { return io::readPngU16(p); }); },
        py::arg("path"), "16-bit single-channel PNG (depth, instance ids) as uint16 (H, W)");
  m.def("read_png_gray8", [](const std::string& p) { return readWithoutGil([&] { return io::readPngGray8(p); }); },
        py::arg("path"), "8-bit single-channel PNG (labels, masks) as uint8 (H, W)");
  m.def("read_color", [](const std::string& p) { return readWithoutGil([&] { return io::readColorImage(p); }); },
        py::arg("path"), "PNG or JPEG colour image as uint8 RGB (H, W, 3)");
}

}  // namespace vklabel::python
